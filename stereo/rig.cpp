#include "stereo/rig.h"

#include <algorithm>
#include <stdexcept>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>

namespace vergence::stereo {

double Screen::width_m() const { return glm::length(lower_right - lower_left); }
double Screen::height_m() const { return glm::length(upper_left - lower_left); }
glm::dvec3 Screen::right() const { return glm::normalize(lower_right - lower_left); }
glm::dvec3 Screen::up() const { return glm::normalize(upper_left - lower_left); }
glm::dvec3 Screen::normal() const { return glm::normalize(glm::cross(right(), up())); }
glm::dvec3 Screen::centre() const {
    return lower_left + 0.5 * (lower_right - lower_left) + 0.5 * (upper_left - lower_left);
}
double Screen::distance(const glm::dvec3& p) const { return glm::dot(p - lower_left, normal()); }

Screen centred_screen(double width_m, double height_m) {
    const double w = width_m / 2, h = height_m / 2;
    return {{-w, -h, 0}, {w, -h, 0}, {-w, h, 0}};
}

std::string_view eye_name(EyeName e) {
    switch (e) {
        case EyeName::left: return "left";
        case EyeName::right: return "right";
        case EyeName::centre: return "centre";
    }
    return "?";
}

StereoRig StereoRig::for_screen(const Screen& screen) { return for_screens({screen}); }

StereoRig StereoRig::for_screens(std::vector<Screen> screens) {
    if (screens.empty()) throw std::invalid_argument("StereoRig: no screens");
    for (const Screen& s : screens)
        if (!(s.width_m() > 0) || !(s.height_m() > 0) || !(glm::length(glm::cross(s.right(), s.up())) > 0.999))
            throw std::invalid_argument("StereoRig: a screen is not a rectangle");
    StereoRig rig;
    rig.screens_ = std::move(screens);
    return rig;
}

StereoRig StereoRig::for_hmd(const FovAngles& left_fov, const FovAngles& right_fov) {
    StereoRig rig;
    rig.hmd_ = true;
    rig.fov_[0] = left_fov;
    rig.fov_[1] = right_fov;
    return rig;
}

void StereoRig::set_ipd(double ipd_m) {
    if (!(ipd_m >= 0)) throw std::invalid_argument("StereoRig::set_ipd: negative");
    ipd_m_ = ipd_m;
}

void StereoRig::set_separation_scale(double s) {
    if (!(s > 0 && s <= 1)) throw std::invalid_argument("StereoRig: separation scale not in (0,1]");
    separation_scale_ = s;
}

void StereoRig::set_convergence(std::optional<double> distance_m) {
    if (distance_m && !(*distance_m > 0))
        throw std::invalid_argument("StereoRig::set_convergence: distance must be positive");
    convergence_m_ = distance_m;
}

void StereoRig::set_clip(double near_m, double far_m) {
    if (!(near_m > 0 && far_m > near_m)) throw std::invalid_argument("StereoRig: bad clip planes");
    near_m_ = near_m;
    far_m_ = far_m;
}

void StereoRig::set_hmd_eye_offsets(const glm::dvec3& left_m, const glm::dvec3& right_m) {
    hmd_offsets_[0] = left_m;
    hmd_offsets_[1] = right_m;
}

// Kooima (2008), section "Generalized perspective projection": the frustum window is the
// screen rectangle seen from the eye, scaled onto the near plane; the view rotates tracking
// space into the screen's basis and moves the eye to the origin.
Eye StereoRig::screen_eye(const Screen& screen, EyeName name, const glm::dvec3& pe,
                          const glm::dvec3& centre_eye) const {
    const glm::dvec3 vr = screen.right(), vu = screen.up(), vn = screen.normal();
    const glm::dvec3 va = screen.lower_left - pe, vb = screen.lower_right - pe, vc = screen.upper_left - pe;
    Eye eye;
    eye.name = name;
    eye.position = pe;
    double d = -glm::dot(va, vn);  // eye to screen plane
    eye.valid = d > 1e-6;
    if (!eye.valid) d = 1e-6;
    const double n = near_m_, scale = n / d;
    eye.frustum = {glm::dot(vr, va) * scale,
                   glm::dot(vr, vb) * scale,
                   glm::dot(vu, va) * scale,
                   glm::dot(vu, vc) * scale,
                   n,
                   far_m_};
    if (convergence_m_) {
        // Move the zero-parallax plane from the screen (distance D from the centre eye) to F:
        // shift this eye's image on the screen by -o (1 - D/F), where o is the eye's offset
        // from the centre eye; on the near plane that is a window shift of o (1 - D/F) n / d.
        // For a centred head this is three.js StereoCamera's (ipd/2) near / focus.
        const double dc = std::max(screen.distance(centre_eye), 1e-6);
        const glm::dvec3 o = pe - centre_eye;
        const double k = (1.0 - dc / *convergence_m_) * scale;
        const double sx = glm::dot(o, vr) * k, sy = glm::dot(o, vu) * k;
        eye.frustum.left += sx;
        eye.frustum.right += sx;
        eye.frustum.bottom += sy;
        eye.frustum.top += sy;
    }
    glm::dmat4 rot(1.0);  // rows vr, vu, vn
    for (int c = 0; c < 3; ++c) {
        rot[c][0] = vr[c];
        rot[c][1] = vu[c];
        rot[c][2] = vn[c];
    }
    eye.view = rot * glm::translate(glm::dmat4(1.0), -pe);
    eye.projection = projection_matrix(eye.frustum);
    return eye;
}

Eye StereoRig::hmd_eye(EyeName name, const glm::dvec3& offset, const FovAngles& fov, const glm::dvec3& head,
                       const glm::dquat& orientation) const {
    Eye eye;
    eye.name = name;
    eye.position = head + orientation * offset;
    eye.frustum = frustum_from_fov(fov, near_m_, far_m_);
    if (convergence_m_) {
        // HMD optics put zero parallax at infinity; converging at F shifts each window
        // towards the centre by o n / F (three.js StereoCamera's eyeSepOnProjection).
        const double sx = -offset.x * near_m_ / *convergence_m_;
        const double sy = -offset.y * near_m_ / *convergence_m_;
        eye.frustum.left += sx;
        eye.frustum.right += sx;
        eye.frustum.bottom += sy;
        eye.frustum.top += sy;
    }
    const glm::dmat4 pose = glm::translate(glm::dmat4(1.0), eye.position) * glm::mat4_cast(orientation);
    eye.view = glm::inverse(pose);
    eye.projection = projection_matrix(eye.frustum);
    return eye;
}

EyeViews StereoRig::eyes(const glm::dvec3& head_position, const glm::dquat& head_orientation,
                         std::size_t screen_index) const {
    const glm::dquat q = glm::normalize(head_orientation);
    const double half = eye_separation() / 2;
    EyeViews out;
    out.eye_separation_m = eye_separation();
    if (hmd_) {
        const glm::dvec3 lo = hmd_offsets_[0] ? *hmd_offsets_[0] * separation_scale_ : glm::dvec3(-half, 0, 0);
        const glm::dvec3 ro = hmd_offsets_[1] ? *hmd_offsets_[1] * separation_scale_ : glm::dvec3(half, 0, 0);
        FovAngles centre_fov{std::min(fov_[0].left, fov_[1].left), std::max(fov_[0].right, fov_[1].right),
                             std::max(fov_[0].up, fov_[1].up), std::min(fov_[0].down, fov_[1].down)};
        out.left = hmd_eye(EyeName::left, lo, fov_[0], head_position, q);
        out.right = hmd_eye(EyeName::right, ro, fov_[1], head_position, q);
        out.centre = hmd_eye(EyeName::centre, (lo + ro) * 0.5, centre_fov, head_position, q);
        if (hmd_offsets_[0]) out.eye_separation_m = glm::length(ro - lo);
        return out;
    }
    const Screen& screen = screens_.at(screen_index);
    const glm::dvec3 x_axis = q * glm::dvec3(1, 0, 0);
    out.left = screen_eye(screen, EyeName::left, head_position - half * x_axis, head_position);
    out.right = screen_eye(screen, EyeName::right, head_position + half * x_axis, head_position);
    out.centre = screen_eye(screen, EyeName::centre, head_position, head_position);
    return out;
}

}  // namespace vergence::stereo
