#pragma once
// Settings of the world camera (world_camera.hpp): how far it sees, how it is
// mounted, and what its pictures look like.
//
// style flat (the default) draws bright silhouettes on a dark noisy
// background; its defaults match scene::SceneStyle, so Otsu splits both kinds
// of synthetic frame alike. style natural draws what a camera over a field
// sees: a sky gradient with clouds above the horizon, a textured ground plane
// below it, obstacles shaded by a sun and ambient light with albedos from a
// range wide enough to hold obstacles darker than the sky and brighter than
// the ground, and a sensor (optics blur, vignetting, auto-exposure, read and
// shot noise, optional motion blur). Scene brightness is in grey levels at
// unit exposure; every random choice is drawn from the camera's seed, noise
// from (seed, frame index), so a seed gives the same pictures every time.

#include <array>

#include "tgboa/core/params.hpp"

namespace tgboa::world {

enum class RenderStyle { kFlat, kNatural };
inline constexpr std::array<core::Choice<RenderStyle>, 2> kRenderStyleChoices{{
    {"flat", RenderStyle::kFlat},
    {"natural", RenderStyle::kNatural},
}};

// Where the camera is fixed: a level gimbal (turns only with the body's yaw)
// or the body itself (rolls and pitches with it: the horizon tilts and moves).
enum class CameraMount { kGimbal, kBody };
inline constexpr std::array<core::Choice<CameraMount>, 2> kCameraMountChoices{{
    {"gimbal", CameraMount::kGimbal},
    {"body", CameraMount::kBody},
}};

struct RenderParams {
  RenderStyle style = RenderStyle::kFlat;
  CameraMount camera_mount = CameraMount::kGimbal;
  double sensing_range_m = 15.0;
  double near_plane_m = 0.05;
  // style flat
  int background_level = 45;
  int background_noise = 12;
  int object_level = 205;
  int object_noise = 12;
  // style natural: the scene
  double sky_zenith_level = 150.0;
  double sky_horizon_level = 215.0;
  double cloud_cover = 0.35;
  double cloud_level = 235.0;
  double cloud_height_m = 300.0;
  double ground_albedo_level = 120.0;
  double ground_texture_contrast = 0.35;
  double ground_texture_m = 0.08;
  double haze_distance_m = 400.0;
  double sun_elevation_min_deg = 20.0;
  double sun_elevation_max_deg = 70.0;
  double ambient = 0.35;
  double obstacle_albedo_min_level = 40.0;
  double obstacle_albedo_max_level = 240.0;
  double obstacle_texture_contrast_max = 0.3;
  // style natural: the sensor
  double blur_sigma_px = 0.8;
  double vignetting = 0.25;
  bool auto_exposure = true;
  double exposure_target_level = 128.0;
  double exposure_adapt = 0.2;
  double read_noise_level = 2.0;
  double shot_noise_gain = 0.05;
  double motion_blur_exposure_ms = 0.0;

  template <class V>
  void visit(V& v) {
    v.choice("style", style, kRenderStyleChoices,
             "flat: bright silhouettes on a dark noisy background (the paper's look); natural: sky, textured ground, "
             "shaded obstacles and a sensor model (docs/world.md)");
    v.choice("camera_mount", camera_mount, kCameraMountChoices,
             "gimbal: level whatever the roll and pitch, turned with the yaw; body: fixed to the body, so the "
             "horizon tilts with roll and moves with pitch");
    v.real("sensing_range_m", sensing_range_m, {0.1, 1e5}, "m",
           "Obstacles whose surface is farther than this from the camera are not drawn");
    v.real("near_plane_m", near_plane_m, {1e-4, 10.0}, "m",
           "Geometry closer than this along the optical axis is clipped away");
    v.integer("background_level", background_level, {0, 255}, "grey levels", "flat: mean background brightness");
    v.integer("background_noise", background_noise, {0, 127}, "grey levels",
              "flat: background noise amplitude (uniform in +-this)");
    v.integer("object_level", object_level, {0, 255}, "grey levels", "flat: mean brightness of obstacle silhouettes");
    v.integer("object_noise", object_noise, {0, 127}, "grey levels",
              "flat: obstacle texture noise amplitude (uniform in +-this)");
    v.real("sky_zenith_level", sky_zenith_level, {0.0, 1000.0}, "grey levels",
           "natural: sky brightness straight up (at unit exposure, as every level below)");
    v.real("sky_horizon_level", sky_horizon_level, {0.0, 1000.0}, "grey levels",
           "natural: sky brightness at the horizon; the ground hazes towards it with distance");
    v.real("cloud_cover", cloud_cover, {0.0, 1.0}, "", "natural: fraction of the sky under seeded clouds");
    v.real("cloud_level", cloud_level, {0.0, 1000.0}, "grey levels", "natural: brightness of a cloud's body");
    v.real("cloud_height_m", cloud_height_m, {10.0, 1e5}, "m",
           "natural: height of the cloud layer (clouds move in the view as a plane at this height)");
    v.real("ground_albedo_level", ground_albedo_level, {0.0, 1000.0}, "grey levels",
           "natural: mean ground brightness under full sun (lit by the sun's elevation and the ambient light)");
    v.real("ground_texture_contrast", ground_texture_contrast, {0.0, 1.0}, "",
           "natural: relative amplitude of the ground's seeded texture (grass, soil, paths)");
    v.real("ground_texture_m", ground_texture_m, {0.005, 10.0}, "m",
           "natural: size of one texel of the finest ground texture on the ground");
    v.real("haze_distance_m", haze_distance_m, {1.0, 1e6}, "m",
           "natural: the ground is 63% hazed to the horizon sky at this distance");
    v.real("sun_elevation_min_deg", sun_elevation_min_deg, {0.0, 90.0}, "deg",
           "natural: the seeded sun's elevation is drawn from [min, max]; its azimuth from a full turn");
    v.real("sun_elevation_max_deg", sun_elevation_max_deg, {0.0, 90.0}, "deg", "natural: see sun_elevation_min_deg");
    v.real("ambient", ambient, {0.0, 1.0}, "",
           "natural: share of the light that comes from the whole sky (a surface turned from the sun gets this)");
    v.real("obstacle_albedo_min_level", obstacle_albedo_min_level, {0.0, 1000.0}, "grey levels",
           "natural: each obstacle's brightness under full sun is drawn from [min, max]");
    v.real("obstacle_albedo_max_level", obstacle_albedo_max_level, {0.0, 1000.0}, "grey levels",
           "natural: see obstacle_albedo_min_level");
    v.real("obstacle_texture_contrast_max", obstacle_texture_contrast_max, {0.0, 1.0}, "",
           "natural: each obstacle's texture amplitude (relative) is drawn from [0, this]");
    v.real("blur_sigma_px", blur_sigma_px, {0.0, 5.0}, "px", "natural: optics blur (Gaussian sigma); 0 is none");
    v.real("vignetting", vignetting, {0.0, 0.9}, "",
           "natural: share of the light lost in the image corners (falls off with the squared radius)");
    v.flag("auto_exposure", auto_exposure,
           "natural: the exposure follows the scene so the mean level tends to exposure_target_level");
    v.real("exposure_target_level", exposure_target_level, {1.0, 254.0}, "grey levels",
           "natural, auto_exposure: the mean image level the exposure aims at");
    v.real("exposure_adapt", exposure_adapt, {0.0, 1.0}, "",
           "natural, auto_exposure: share of the remaining exposure error corrected each frame (1: at once)");
    v.real("read_noise_level", read_noise_level, {0.0, 64.0}, "grey levels",
           "natural: sensor read noise (Gaussian sigma), the same at every level");
    v.real("shot_noise_gain", shot_noise_gain, {0.0, 10.0}, "grey levels",
           "natural: shot noise variance per grey level of signal (sigma^2 = read^2 + gain x level)");
    v.real("motion_blur_exposure_ms", motion_blur_exposure_ms, {0.0, 100.0}, "ms",
           "natural: exposure time over which the view's yaw and pitch rates smear it; 0 is none");
  }
  // Throws core::ConfigError when near_plane_m is not below sensing_range_m,
  // when flat objects would not be brighter than the flat background, or when
  // a natural [min, max] range is reversed.
  void validate() const;
};

}  // namespace tgboa::world
