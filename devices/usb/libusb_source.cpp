#include "devices/usb/libusb_source.h"

#include <libusb-1.0/libusb.h>

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <set>
#include <thread>

#include "base/input_file.h"
#include "devices/device_identity.h"

namespace vergence::devices::usb {

// The context and its event thread, shared by the source and every transport it opened (a
// transport's transfers need the event loop until the last one is done).
class LibusbContext {
public:
    static Result<std::shared_ptr<LibusbContext>> create() {
        libusb_context* ctx = nullptr;
        if (const int rc = libusb_init(&ctx); rc != 0) return Error{std::string("libusb_init: ") + libusb_strerror(rc)};
        auto c = std::shared_ptr<LibusbContext>(new LibusbContext(ctx));
        c->thread_ = std::thread([raw = c.get()] { raw->loop(); });
        return c;
    }
    ~LibusbContext() {
        stop_ = true;
        libusb_interrupt_event_handler(ctx_);
        if (thread_.joinable()) thread_.join();
        libusb_exit(ctx_);
    }
    libusb_context* get() const { return ctx_; }

private:
    explicit LibusbContext(libusb_context* ctx) : ctx_(ctx) {}
    void loop() {
        while (!stop_) {
            timeval tv{0, 100'000};
            libusb_handle_events_timeout_completed(ctx_, &tv, nullptr);
        }
    }
    libusb_context* ctx_;
    std::atomic<bool> stop_{false};
    std::thread thread_;
};

namespace {

libusb_device* dev_of(void* p) { return static_cast<libusb_device*>(p); }

UsbStatus status_of(libusb_transfer_status s) {
    switch (s) {
        case LIBUSB_TRANSFER_COMPLETED: return UsbStatus::completed;
        case LIBUSB_TRANSFER_TIMED_OUT: return UsbStatus::timed_out;
        case LIBUSB_TRANSFER_STALL: return UsbStatus::stalled;
        case LIBUSB_TRANSFER_NO_DEVICE: return UsbStatus::no_device;
        case LIBUSB_TRANSFER_OVERFLOW: return UsbStatus::overflow;
        case LIBUSB_TRANSFER_CANCELLED: return UsbStatus::cancelled;
        default: return UsbStatus::error;
    }
}

std::string usb_path(libusb_device* d) {
    char b[32];
    std::snprintf(b, sizeof b, "usb:%03u/%03u", libusb_get_bus_number(d), libusb_get_device_address(d));
    return b;
}

// The device's folder in sysfs (/sys/bus/usb/devices/B-P.P...), from its port numbers: its
// product, manufacturer and serial strings are there, read without talking to the device.
std::string sysfs_dir(libusb_device* d) {
    std::uint8_t ports[8];
    const int n = libusb_get_port_numbers(d, ports, 8);
    if (n <= 0) return {};
    std::string p = "/sys/bus/usb/devices/" + std::to_string(libusb_get_bus_number(d)) + "-";
    for (int i = 0; i < n; ++i) p += (i ? "." : "") + std::to_string(ports[i]);
    return p;
}

// The first line of a sysfs attribute; empty when the device has none.
std::string sysfs_string(const std::string& dir, const char* name) {
    if (dir.empty()) return {};
    auto text = read_input_file(dir + "/" + name);
    if (!text) return {};
    return text->substr(0, text->find('\n'));
}

// The shared state of one transport: in-flight transfers and finished ones.
struct TransportState {
    std::mutex mutex;
    std::condition_variable cv;
    std::deque<UsbCompletion> done;
    std::map<std::uint64_t, libusb_transfer*> in_flight;
    Clock* clock = nullptr;
};

struct Pending {
    std::shared_ptr<TransportState> state;
    std::uint64_t id = 0;
    std::vector<std::uint8_t> buffer;
    bool control_in = false;
};

void LIBUSB_CALL transfer_done(libusb_transfer* t) {
    auto* p = static_cast<Pending*>(t->user_data);
    UsbCompletion c;
    c.id = p->id;
    c.status = status_of(t->status);
    c.completed = p->state->clock->now();
    if (t->endpoint & 0x80) {
        const std::size_t skip = t->type == LIBUSB_TRANSFER_TYPE_CONTROL ? LIBUSB_CONTROL_SETUP_SIZE : 0;
        c.data.assign(p->buffer.begin() + static_cast<long>(skip),
                      p->buffer.begin() + static_cast<long>(skip) + t->actual_length);
    }
    {
        std::lock_guard lock(p->state->mutex);
        p->state->in_flight.erase(p->id);
        p->state->done.push_back(std::move(c));
    }
    p->state->cv.notify_all();
    libusb_free_transfer(t);
    delete p;
}

class LibusbTransport final : public UsbTransport {
public:
    LibusbTransport(std::shared_ptr<LibusbContext> ctx, libusb_device_handle* h, int interface, UsbDeviceInfo info,
                    Clock& clock)
        : ctx_(std::move(ctx)), handle_(h), interface_(interface), info_(std::move(info)),
          state_(std::make_shared<TransportState>()) {
        state_->clock = &clock;
    }
    ~LibusbTransport() override {
        {
            std::unique_lock lock(state_->mutex);
            for (auto& [id, t] : state_->in_flight) libusb_cancel_transfer(t);
            // The callbacks come on the event thread; a vanished device completes them too.
            state_->cv.wait_for(lock, std::chrono::seconds(2), [&] { return state_->in_flight.empty(); });
        }
        libusb_release_interface(handle_, interface_);
        libusb_close(handle_);
    }

    const UsbDeviceInfo& info() const override { return info_; }

    Result<std::uint64_t> submit(const UsbTransfer& t) override {
        libusb_transfer* x = libusb_alloc_transfer(0);
        if (!x) return Error{"libusb_alloc_transfer failed"};
        auto* p = new Pending{state_, 0, {}, false};
        const unsigned timeout_ms = 0;  // interrupt IN waits for the device
        switch (t.type) {
            case UsbTransferType::control: {
                p->buffer.resize(LIBUSB_CONTROL_SETUP_SIZE + t.setup.length);
                libusb_fill_control_setup(p->buffer.data(), t.setup.request_type, t.setup.request, t.setup.value,
                                          t.setup.index, t.setup.length);
                if (!(t.setup.request_type & 0x80))
                    std::copy_n(t.data.begin(), std::min<std::size_t>(t.data.size(), t.setup.length),
                                p->buffer.begin() + LIBUSB_CONTROL_SETUP_SIZE);
                libusb_fill_control_transfer(x, handle_, p->buffer.data(), transfer_done, p, 1000);
                break;
            }
            case UsbTransferType::interrupt:
            case UsbTransferType::bulk: {
                if (t.in()) p->buffer.assign(t.length, 0);
                else p->buffer = t.data;
                (t.type == UsbTransferType::interrupt ? libusb_fill_interrupt_transfer : libusb_fill_bulk_transfer)(
                    x, handle_, t.endpoint, p->buffer.data(), static_cast<int>(p->buffer.size()), transfer_done, p,
                    timeout_ms);
                break;
            }
        }
        std::lock_guard lock(state_->mutex);
        p->id = next_id_++;
        if (const int rc = libusb_submit_transfer(x); rc != 0) {
            libusb_free_transfer(x);
            delete p;
            if (rc == LIBUSB_ERROR_NO_DEVICE) return Error{info_.path + ": the device is gone"};
            return Error{info_.path + ": libusb_submit_transfer: " + libusb_strerror(rc)};
        }
        state_->in_flight[p->id] = x;
        return p->id;
    }

    Result<std::optional<UsbCompletion>> next_completion(Duration timeout) override {
        std::unique_lock lock(state_->mutex);
        if (state_->done.empty() && timeout > 0)
            state_->cv.wait_for(lock, std::chrono::nanoseconds(timeout), [&] { return !state_->done.empty(); });
        if (state_->done.empty()) return std::optional<UsbCompletion>();
        UsbCompletion c = std::move(state_->done.front());
        state_->done.pop_front();
        return std::optional<UsbCompletion>(std::move(c));
    }

private:
    std::shared_ptr<LibusbContext> ctx_;
    libusb_device_handle* handle_;
    int interface_;
    UsbDeviceInfo info_;
    std::shared_ptr<TransportState> state_;
    std::uint64_t next_id_ = 1;
};

int LIBUSB_CALL on_hotplug(libusb_context*, libusb_device* dev, libusb_hotplug_event event, void* user) {
    static_cast<LibusbSource*>(user)->enqueue({event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED, libusb_ref_device(dev)});
    return 0;  // stay registered
}

}  // namespace

void LibusbSource::enqueue(Queued q) {
    std::lock_guard lock(mutex_);
    queue_.push_back(q);
}

Result<std::unique_ptr<LibusbSource>> LibusbSource::create(Clock& clock, LibusbSourceOptions options) {
    auto ctx = LibusbContext::create();
    if (!ctx) return ctx.error();
    std::unique_ptr<LibusbSource> s(new LibusbSource(clock, std::move(options)));
    s->context_ = std::move(*ctx);
    if (!libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG)) return Error{"this libusb has no hotplug support"};
    // LIBUSB_HOTPLUG_ENUMERATE: the devices already there arrive first, as events.
    const int rc = libusb_hotplug_register_callback(
        s->context_->get(),
        static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED | LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
        LIBUSB_HOTPLUG_ENUMERATE, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY, LIBUSB_HOTPLUG_MATCH_ANY,
        on_hotplug, s.get(), &s->hotplug_handle_);
    if (rc != LIBUSB_SUCCESS) return Error{std::string("libusb_hotplug_register_callback: ") + libusb_strerror(rc)};
    return s;
}

LibusbSource::~LibusbSource() {
    if (context_) libusb_hotplug_deregister_callback(context_->get(), hotplug_handle_);
    std::lock_guard lock(mutex_);
    for (const Queued& q : queue_) libusb_unref_device(dev_of(q.device));
    for (auto& [path, p] : present_) libusb_unref_device(dev_of(p.device));
}

std::vector<DeviceDescriptor> LibusbSource::describe(void* device) const {
    libusb_device* dev = dev_of(device);
    std::vector<DeviceDescriptor> out;
    libusb_device_descriptor dd{};
    if (libusb_get_device_descriptor(dev, &dd) != 0) return out;
    libusb_config_descriptor* cfg = nullptr;
    if (libusb_get_active_config_descriptor(dev, &cfg) != 0 || !cfg) return out;
    const std::string dir = sysfs_dir(dev);
    std::string name = sysfs_string(dir, "manufacturer");
    const std::string product = sysfs_string(dir, "product");
    if (!product.empty()) name = name.empty() ? product : name + " " + product;
    if (name.empty()) {
        char b[32];
        std::snprintf(b, sizeof b, "USB device %04x:%04x", dd.idVendor, dd.idProduct);
        name = b;
    }
    for (int i = 0; i < cfg->bNumInterfaces; ++i) {
        if (cfg->interface[i].num_altsetting < 1) continue;
        const libusb_interface_descriptor& alt = cfg->interface[i].altsetting[0];
        DeviceDescriptor d;
        d.path = usb_path(dev) + (cfg->bNumInterfaces > 1 ? ":" + std::to_string(alt.bInterfaceNumber) : "");
        d.name = name;
        d.serial = sysfs_string(dir, "serial");
        d.source = "libusb";
        d.transport = TransportKind::usb;
        d.bus = 3;
        d.vendor = dd.idVendor;
        d.product = dd.idProduct;
        d.interface_class = alt.bInterfaceClass;
        d.interface_subclass = alt.bInterfaceSubClass;
        d.interface_protocol = alt.bInterfaceProtocol;
        d.interface_number = alt.bInterfaceNumber;
        d.role = options_.role;
        out.push_back(std::move(d));
    }
    libusb_free_config_descriptor(cfg);
    return out;
}

std::vector<HotplugEvent> LibusbSource::poll(Time) {
    std::deque<Queued> q;
    {
        std::lock_guard lock(mutex_);
        q.swap(queue_);
    }
    std::vector<HotplugEvent> events;
    for (const Queued& e : q) {
        if (e.arrived) {
            for (DeviceDescriptor& d : describe(e.device)) {
                if (present_.contains(d.path) || (options_.wanted && !options_.wanted(d))) continue;
                present_[d.path] = {libusb_ref_device(dev_of(e.device)), d};
                events.push_back({HotplugEvent::Kind::added, d});
            }
        } else {
            for (auto it = present_.begin(); it != present_.end();) {
                if (it->second.device != e.device) {
                    ++it;
                    continue;
                }
                events.push_back({HotplugEvent::Kind::removed, it->second.descriptor});
                libusb_unref_device(dev_of(it->second.device));
                it = present_.erase(it);
            }
        }
        libusb_unref_device(dev_of(e.device));
    }
    return events;
}

Result<Transport> LibusbSource::open(const DeviceDescriptor& d) {
    const auto it = present_.find(d.path);
    if (it == present_.end()) return Error{d.path + ": not present"};
    libusb_device* dev = dev_of(it->second.device);
    libusb_device_handle* h = nullptr;
    if (const int rc = libusb_open(dev, &h); rc != 0) {
        if (rc == LIBUSB_ERROR_ACCESS)
            return Error{d.path + ": permission denied; install udev/70-vergence.rules (see the README)"};
        return Error{d.path + ": libusb_open: " + libusb_strerror(rc)};
    }
    libusb_set_auto_detach_kernel_driver(h, 1);
    if (const int rc = libusb_claim_interface(h, d.interface_number); rc != 0) {
        libusb_close(h);
        return Error{d.path + ": claiming interface " + std::to_string(d.interface_number) + ": " +
                     libusb_strerror(rc)};
    }
    UsbDeviceInfo info = usb_info(d);
    libusb_config_descriptor* cfg = nullptr;
    if (libusb_get_active_config_descriptor(dev, &cfg) == 0 && cfg) {
        for (int i = 0; i < cfg->bNumInterfaces; ++i) {
            if (cfg->interface[i].num_altsetting < 1) continue;
            const libusb_interface_descriptor& alt = cfg->interface[i].altsetting[0];
            if (alt.bInterfaceNumber != d.interface_number) continue;
            for (int e = 0; e < alt.bNumEndpoints; ++e) {
                const libusb_endpoint_descriptor& ep = alt.endpoint[e];
                info.endpoints.push_back({ep.bEndpointAddress, ep.bmAttributes, ep.wMaxPacketSize, ep.bInterval});
            }
        }
        libusb_free_config_descriptor(cfg);
    }
    Transport t;
    t.usb = std::make_unique<LibusbTransport>(context_, h, d.interface_number, std::move(info), clock_);
    return t;
}

std::vector<DeviceDescriptor> enumerate_usb() {
    VirtualClock clock(0);
    auto s = LibusbSource::create(clock, {});
    if (!s) return {};
    std::vector<DeviceDescriptor> out;
    for (const HotplugEvent& e : (*s)->poll(0)) out.push_back(e.device);
    return out;
}

}  // namespace vergence::devices::usb
