#pragma once
// Write a take as BVH (Y up as the take is, the Frame Time kept).
//
// Each joint gets three rotation channels in its chosen order, re-expressed from
// the take's C_j R_j C_j^-1 (the same world motion: take_world_positions of the
// file read back equals the take's), each frame's Euler angles the solution
// nearest the previous frame's, so tracks stay continuous (no 2 pi jumps or
// branch flips). A joint that keeps its own channels (identity axis, order kept)
// is written verbatim. Numbers are the shortest decimal that reads back to the
// same double, so bvh_read(bvh_write(t)) gives t's numbers exactly.
//
// Joints are written depth first from each root (a take whose joints are in
// another parents-first order reads back in that file order).
#include <ostream>
#include <string>
#include <vector>

#include "marionette/mocap/take.h"

namespace marionette {

struct bvh_write_options {
  // BVH channel orders, first channel first ("ZXY" writes Zrotation Xrotation
  // Yrotation, R = Rz Rx Ry): none keeps each joint's own rotation channels, one
  // sets every joint, J gives one per joint (take order); "" in a list keeps that
  // joint's own.
  std::vector<std::string> rotation_orders;
  // false: position channels on the roots and on joints whose take has position
  // channels (nothing animated is dropped); true: on every joint.
  bool positions_all = false;
};

//   out   where the text goes
//   t     a take (check_take'd: throws invalid_input when inconsistent)
void bvh_write(std::ostream& out, const take& t, const bvh_write_options& options = {});

// To the file at `path` (throws invalid_input naming it when it cannot be written).
void bvh_write(const std::string& path, const take& t, const bvh_write_options& options = {});

}  // namespace marionette
