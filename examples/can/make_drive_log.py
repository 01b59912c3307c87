#!/usr/bin/env python3
"""Writes drive.log: 8 s of the example wheel (examples/can/wheel.dbc) in candump -l format.

The steering angle follows a slow sine (90 degrees either way), the throttle ramps up and
holds, the brake comes on near the end, and the right paddle is pressed once. Each signal is
placed bit by bit as the DBC says (Intel: least significant bit at the start bit, upwards;
Motorola: most significant bit at the start bit, sawtooth downwards), independently of
Vergence's own encoder. Run: python3 make_drive_log.py > drive.log
"""
import math


def put_intel(data, start, length, raw):
    for i in range(length):
        bit = start + i
        if raw >> i & 1:
            data[bit // 8] |= 1 << (bit % 8)


def put_motorola(data, start, length, raw):
    bit = start
    for i in range(length - 1, -1, -1):  # from the most significant bit down
        if raw >> i & 1:
            data[bit // 8] |= 1 << (bit % 8)
        bit = bit + 15 if bit % 8 == 0 else bit - 1


def signed(value, length):
    return value & ((1 << length) - 1)


T0 = 1765000000.0  # 2025-12-06, an arbitrary absolute start as candump -l writes
lines = []
for k in range(800):  # 100 Hz for 8 s
    t = k / 100.0
    angle = 90.0 * math.sin(2 * math.pi * t / 8.0)
    rate = 90.0 * 2 * math.pi / 8.0 * math.cos(2 * math.pi * t / 8.0)
    throttle = min(60.0, t * 30.0) if t < 6.0 else 0.0
    brake = 80.0 if t >= 6.5 else 0.0
    paddle_right = 1 if 2.0 <= t < 2.1 else 0
    wheel = bytearray(8)
    put_intel(wheel, 0, 16, signed(round(angle / 0.1), 16))
    put_intel(wheel, 16, 16, signed(round(rate), 16))
    put_intel(wheel, 33, 1, paddle_right)
    put_intel(wheel, 36, 2, 1)  # Mode: Sport
    put_intel(wheel, 56, 4, k % 16)
    pedals = bytearray(8)
    put_motorola(pedals, 7, 10, round(throttle / 0.1))
    put_motorola(pedals, 21, 10, round(brake / 0.1))
    stamp = T0 + t
    lines.append("(%.6f) vcan0 100#%s" % (stamp, wheel.hex().upper()))
    lines.append("(%.6f) vcan0 101#%s" % (stamp + 0.0002, pedals.hex().upper()))
print("\n".join(lines))
