#pragma once
// Transition only: the adapter is tgboa::sources::VideoFrameSource
// (tgboa/sources/video_frame_source.hpp). Kept until the old bench files in
// src/app that include this name are gone from the history; delete then.
#include "tgboa/sources/video_frame_source.hpp"

namespace tgboa::app {
using sources::VideoFrameSource;
}  // namespace tgboa::app
