#pragma once
// A motion-capture take: a joint hierarchy and the values of its channels on every
// frame, in the file's own axes and units (BVH and ASF/AMC are Y up; angles in
// degrees, whatever the file used). It is what every mocap reader produces and
// every writer consumes, so BVH, ASF/AMC and the Blender side share one meaning:
//
//   local_j(f) = T(t_j(f)) * C_j * R_j(f) * C_j^-1       world_j = world_parent(j) * local_j
//
//   t_j   OFFSET (offsets.row(j)); when the joint has position channels, their values
//         instead (a missing axis reads 0), as Blender's importer and MotionBuilder read
//         them: the root's position channels are its place in the world.
//   R_j   the product of the joint's rotation channels in file order, applied to column
//         vectors: CHANNELS Zrotation Xrotation Yrotation gives R = Rz * Rx * Ry (BVH's
//         convention; an ASF dof "rx ry rz" is stored as Z, Y, X to mean the same).
//   C_j   the joint's frame at rest (ASF `axis`), identity for BVH.
//
// A joint's rest position is the sum of the offsets up its chain; an End Site is the
// tip of a leaf, end_sites.row(j) from joint j, NaN where the joint has none.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace marionette {

enum class channel : std::uint8_t { x_position, y_position, z_position, x_rotation, y_rotation, z_rotation };

struct take {
  using Rows3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
  using Rows4d = Eigen::Matrix<double, Eigen::Dynamic, 4, Eigen::RowMajor>;
  using Motion = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  std::vector<std::string> names;              // J joint names, unique, parents before children
  std::vector<int> parents;                    // J, -1 for a root (a take may have several)
  Rows3d offsets;                              // J by 3, from the parent joint (roots: from the origin)
  Rows3d end_sites;                            // J by 3, from the joint; NaN rows where there is none
  std::vector<std::vector<channel>> channels;  // J lists, each in file order
  std::vector<int> channel_start;              // J: column of the joint's first channel in motion
  Rows4d axes;                                 // J by 4, (w, x, y, z) unit quaternions C_j
  double frame_time = 0.0;                     // seconds between frames
  Motion motion;                               // #frames by #channels (sum of the lists' sizes)
};

// "Xposition" ... "Zrotation", BVH's spelling of a channel.
const char* channel_name(channel c);

// Throws invalid_input unless `t` is one consistent take: J >= 1 joints with unique
// non-empty one-line names, parents before children, every per-joint array of
// length J, no channel twice in a joint, channel_start the running sum of the
// channel counts, motion with >= 1 frame and exactly that many columns, unit
// axes, a positive frame time, and every number finite (end_sites rows: finite
// or all NaN). The message names the first offending joint or frame.
void check_take(const take& t);

}  // namespace marionette
