#include "stereo/parallax.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vergence::stereo {
namespace {

double limit_m(const ParallaxViewing& v, double degrees) {
    return 2.0 * v.screen_distance_m * std::tan(degrees * std::numbers::pi / 360.0);
}

}  // namespace

double screen_parallax_m(const ParallaxViewing& v, double depth_m) {
    return v.eye_separation_m * v.screen_distance_m * (1.0 / v.convergence_m - 1.0 / depth_m);
}

ParallaxValue parallax_value(const ParallaxViewing& v, double p) {
    ParallaxValue out;
    out.mm = p * 1000.0;
    out.px = p / v.screen_width_m * v.screen_width_px;
    out.percent_width = p / v.screen_width_m * 100.0;
    out.degrees = 2.0 * std::atan(p / (2.0 * v.screen_distance_m)) * 180.0 / std::numbers::pi;
    return out;
}

double crossed_limit_m(const ParallaxViewing& v, const ParallaxBudget& b) { return limit_m(v, b.crossed_deg); }

double uncrossed_limit_m(const ParallaxViewing& v, const ParallaxBudget& b) {
    return std::min(limit_m(v, b.uncrossed_deg), v.ipd_m);
}

ParallaxReport parallax_report(const ParallaxViewing& v, double near_depth_m, double far_depth_m,
                               const ParallaxBudget& b) {
    ParallaxReport r;
    r.near_depth_m = near_depth_m;
    r.far_depth_m = far_depth_m;
    const double pn = screen_parallax_m(v, near_depth_m), pf = screen_parallax_m(v, far_depth_m);
    r.nearest = parallax_value(v, pn);
    r.farthest = parallax_value(v, pf);
    // A tiny tolerance so that a separation fitted exactly to the budget counts as inside.
    const double tol = 1e-9;
    r.crossed_over = pn < 0 && -pn > crossed_limit_m(v, b) + tol;
    r.uncrossed_over = pf > 0 && pf > uncrossed_limit_m(v, b) + tol;
    return r;
}

double fit_eye_separation(const ParallaxViewing& v, double near_depth_m, double far_depth_m, const ParallaxBudget& b) {
    // P is linear in e: P = e * k(z) with k(z) = D (1/F - 1/z).
    double e = v.ipd_m;
    const double kn = v.screen_distance_m * (1.0 / v.convergence_m - 1.0 / near_depth_m);
    const double kf = v.screen_distance_m * (1.0 / v.convergence_m - 1.0 / far_depth_m);
    if (kn < 0) e = std::min(e, crossed_limit_m(v, b) / -kn);
    if (kf > 0) e = std::min(e, uncrossed_limit_m(v, b) / kf);
    return e;
}

}  // namespace vergence::stereo
