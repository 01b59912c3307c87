// A physical stereo rig: screens in metres in tracking space and two eyes from a head pose.
// Per-eye view and projection follow Kooima's generalized perspective projection
// ("Generalized Perspective Projection", R. Kooima, 2008), which covers a desktop monitor,
// a head-tracked screen and CAVE walls alike; an HMD rig uses per-eye field-of-view angles
// as OpenXR reports them. Eye axes stay parallel: toe-in is never used.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "stereo/frustum.h"

namespace vergence::stereo {

inline constexpr double kDefaultIpdM = 0.063;

// A planar rectangular screen given by three corners in tracking space (metres), as Kooima
// names them: pa lower left, pb lower right, pc upper left.
struct Screen {
    glm::dvec3 lower_left{-0.3, -0.17, 0}, lower_right{0.3, -0.17, 0}, upper_left{-0.3, 0.17, 0};

    double width_m() const;
    double height_m() const;
    glm::dvec3 right() const;  // unit vector along the bottom edge (Kooima's vr)
    glm::dvec3 up() const;  // unit vector along the left edge (vu)
    glm::dvec3 normal() const;  // unit normal towards the viewer (vn)
    glm::dvec3 centre() const;
    // Signed distance of a point from the screen plane, positive on the viewer's side.
    double distance(const glm::dvec3& p) const;
};

// A screen width x height metres centred at the origin in the x-y plane, facing +z.
Screen centred_screen(double width_m, double height_m);

enum class EyeName { left, right, centre };
std::string_view eye_name(EyeName e);

struct Eye {
    EyeName name = EyeName::centre;
    glm::dvec3 position{0.0};  // tracking space, metres
    glm::dmat4 view{1.0};  // tracking space -> eye space
    glm::dmat4 projection{1.0};  // eye space -> clip space (OpenGL depth range)
    Frustum frustum;  // the window on the near plane, eye space metres
    bool valid = true;  // false when the eye is on or behind the screen plane
};

struct EyeViews {
    Eye left, right, centre;  // centre: the cyclopean eye, for picking, billboards and LOD
    double eye_separation_m = kDefaultIpdM;  // the separation actually used this frame
};

class StereoRig {
public:
    // A rig for one screen (a monitor, a projection wall, a head-tracked display).
    static StereoRig for_screen(const Screen& screen);
    // A rig for several screens seen from one head (CAVE walls, a multi-monitor desk): each
    // screen gets its own pair of eyes through eyes(..., screen_index).
    static StereoRig for_screens(std::vector<Screen> screens);
    // A head-mounted display: each eye's field of view (OpenXR angles) and its offset from
    // the head origin in head coordinates. Offsets default to -+ipd/2 along x.
    static StereoRig for_hmd(const FovAngles& left_fov, const FovAngles& right_fov);

    void set_ipd(double ipd_m);  // eye separation, metres (default 63 mm)
    double ipd() const { return ipd_m_; }
    // Scales the eye separation used for rendering, in (0, 1]; the parallax budget's
    // automatic mode sets it. The IPD itself stays the viewer's.
    void set_separation_scale(double s);
    double separation_scale() const { return separation_scale_; }
    double eye_separation() const { return ipd_m_ * separation_scale_; }
    // Zero-parallax distance from the eyes. Unset: the physical screen (HMD: infinity).
    void set_convergence(std::optional<double> distance_m);
    std::optional<double> convergence() const { return convergence_m_; }
    void set_clip(double near_m, double far_m);
    double near_clip() const { return near_m_; }
    double far_clip() const { return far_m_; }
    // Eye offsets of an HMD in head coordinates; ignored by a screen rig.
    void set_hmd_eye_offsets(const glm::dvec3& left_m, const glm::dvec3& right_m);

    bool is_hmd() const { return hmd_; }
    std::size_t screen_count() const { return screens_.size(); }
    const Screen& screen(std::size_t index = 0) const { return screens_.at(index); }

    // Left, right and centre eye for a head pose in tracking space, for one screen (an HMD
    // has none: the index is ignored). The head position is the centre (cyclopean) eye; the
    // eyes sit at +-separation/2 along the head's x axis.
    EyeViews eyes(const glm::dvec3& head_position, const glm::dquat& head_orientation,
                  std::size_t screen_index = 0) const;

private:
    Eye screen_eye(const Screen& screen, EyeName name, const glm::dvec3& pe, const glm::dvec3& centre_eye) const;
    Eye hmd_eye(EyeName name, const glm::dvec3& offset, const FovAngles& fov, const glm::dvec3& head,
                const glm::dquat& orientation) const;

    bool hmd_ = false;
    std::vector<Screen> screens_;
    FovAngles fov_[2];
    std::optional<glm::dvec3> hmd_offsets_[2];
    double ipd_m_ = kDefaultIpdM;
    double separation_scale_ = 1.0;
    std::optional<double> convergence_m_;
    double near_m_ = 0.05, far_m_ = 100.0;
};

}  // namespace vergence::stereo
