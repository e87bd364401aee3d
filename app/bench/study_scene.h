#pragma once
// The coursework's §4 experiment as SPEC §7 lays it out.
#include <texview/scene.h>

namespace texview {

Scene makeStudyScene(Shape shape, int count, bool textured);

}  // namespace texview
