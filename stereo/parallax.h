// Screen parallax of a scene's depth range, and the budget it must fit.
// Parallax P of a point at depth z (metres from the eyes along the screen normal), viewed at
// distance D from the screen with eye separation e and zero parallax at distance F:
//     P = e D (1/F - 1/z)
// (Kooima's frustum gives e (1 - D/z) when F = D). P < 0 is crossed (in front of the
// zero-parallax plane), P > 0 uncrossed (behind it). Angles are the visual angle the
// parallax subtends at the screen: 2 atan(|P| / 2D).
#pragma once

namespace vergence::stereo {

struct ParallaxViewing {
    double eye_separation_m = 0.063;  // the separation rendered with
    double ipd_m = 0.063;  // the viewer's own IPD (the divergence limit)
    double screen_distance_m = 0.65;  // D, from the centre eye to the screen plane
    double convergence_m = 0.65;  // F, the zero-parallax distance
    double screen_width_m = 0.6;
    int screen_width_px = 960;  // pixels across the screen width (one eye's image)
};

struct ParallaxBudget {
    double crossed_deg = 1.0;  // largest crossed (negative) parallax
    double uncrossed_deg = 1.0;  // largest uncrossed (positive) parallax
    // Uncrossed parallax is never allowed beyond the IPD (the eyes would diverge).
};

struct ParallaxValue {
    double mm = 0, px = 0, percent_width = 0, degrees = 0;  // signed
};

struct ParallaxReport {
    double near_depth_m = 0, far_depth_m = 0;  // the depth range it was computed from
    ParallaxValue nearest;  // parallax of the nearest point
    ParallaxValue farthest;  // parallax of the farthest point
    bool crossed_over = false;  // nearest exceeds the crossed budget
    bool uncrossed_over = false;  // farthest exceeds the uncrossed budget
    bool over_budget() const { return crossed_over || uncrossed_over; }
};

// P in metres for a point at depth z > 0.
double screen_parallax_m(const ParallaxViewing& v, double depth_m);
ParallaxValue parallax_value(const ParallaxViewing& v, double parallax_m);

// The uncrossed and crossed limits of the budget, in metres on the screen.
double crossed_limit_m(const ParallaxViewing& v, const ParallaxBudget& b);
double uncrossed_limit_m(const ParallaxViewing& v, const ParallaxBudget& b);

ParallaxReport parallax_report(const ParallaxViewing& v, double near_depth_m, double far_depth_m,
                               const ParallaxBudget& b);

// The largest eye separation, at most the IPD, that puts [near, far] inside the budget.
double fit_eye_separation(const ParallaxViewing& v, double near_depth_m, double far_depth_m, const ParallaxBudget& b);

}  // namespace vergence::stereo
