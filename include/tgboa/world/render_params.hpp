#pragma once
// Settings of the world camera (world_camera.hpp): how far it sees and the
// grey levels of objects and background. The defaults match
// scene::SceneStyle, so Otsu splits both kinds of synthetic frame alike.

#include "tgboa/core/params.hpp"

namespace tgboa::world {

struct RenderParams {
  double sensing_range_m = 15.0;
  double near_plane_m = 0.05;
  int background_level = 45;
  int background_noise = 12;
  int object_level = 205;
  int object_noise = 12;

  template <class V>
  void visit(V& v) {
    v.real("sensing_range_m", sensing_range_m, {0.1, 1e5}, "m",
           "Obstacles whose surface is farther than this from the camera are not drawn");
    v.real("near_plane_m", near_plane_m, {1e-4, 10.0}, "m",
           "Geometry closer than this along the optical axis is clipped away");
    v.integer("background_level", background_level, {0, 255}, "grey levels", "Mean background brightness");
    v.integer("background_noise", background_noise, {0, 127}, "grey levels",
              "Background noise amplitude (uniform in +-this)");
    v.integer("object_level", object_level, {0, 255}, "grey levels", "Mean brightness of obstacle silhouettes");
    v.integer("object_noise", object_noise, {0, 127}, "grey levels",
              "Obstacle texture noise amplitude (uniform in +-this)");
  }
  // Throws core::ConfigError when near_plane_m is not below sensing_range_m or
  // objects would not be brighter than the background.
  void validate() const;
};

}  // namespace tgboa::world
