#pragma once
// Small takes for the mocap tests: built by hand (closed forms) or at random.
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "marionette/mocap/take.h"

namespace marionette::take_testing {

// A take of `parents`, every joint's channels given, `frames` frames of zeros.
inline take make_take(const std::vector<int>& parents, const std::vector<std::vector<channel>>& channels,
                      int frames = 1) {
  take t;
  const int J = int(parents.size());
  for (int j = 0; j < J; ++j) t.names.push_back("j" + std::to_string(j));
  t.parents = parents;
  t.offsets = take::Rows3d::Zero(J, 3);
  t.end_sites = take::Rows3d::Constant(J, 3, std::numeric_limits<double>::quiet_NaN());
  t.channels = channels;
  int c = 0;
  for (int j = 0; j < J; ++j) {
    t.channel_start.push_back(c);
    c += int(channels[j].size());
  }
  t.axes = take::Rows4d::Zero(J, 4);
  t.axes.col(0).setOnes();
  t.frame_time = 1.0 / 30;
  t.motion = take::Motion::Zero(frames, c);
  return t;
}

// A random take: random parents-first forest, random rotation orders, position
// channels on the roots, smooth angles (degrees) of up to ~70 from zero.
inline take random_take(std::mt19937& gen, int J, int frames, bool random_axes = false) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<int> parents;
  std::vector<std::vector<channel>> channels;
  const char* const orders[] = {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"};
  for (int j = 0; j < J; ++j) {
    parents.push_back(j == 0 || u(gen) < -0.8 ? -1 : int(std::uniform_int_distribution<int>(0, j - 1)(gen)));
    std::vector<channel> ch;
    if (parents[j] < 0) ch = {channel::x_position, channel::y_position, channel::z_position};
    for (const char* a = orders[j % 6]; *a; ++a) ch.push_back(channel(int(channel::x_rotation) + (*a - 'X')));
    channels.push_back(ch);
  }
  take t = make_take(parents, channels, frames);
  for (int j = 0; j < J; ++j) {
    t.offsets.row(j) = Eigen::RowVector3d(u(gen), u(gen), u(gen));
    if (random_axes) t.axes.row(j) = Eigen::RowVector4d(u(gen), u(gen), u(gen), u(gen)).normalized();
  }
  for (int c = 0; c < t.motion.cols(); ++c) {
    const double base = 40 * u(gen), amp = 30 * std::abs(u(gen)), w = 0.05 + 0.1 * std::abs(u(gen)), ph = 3 * u(gen);
    for (int f = 0; f < frames; ++f) t.motion(f, c) = base + amp * std::sin(w * f + ph);
  }
  return t;
}

// Row f * J + j of a #frames * J by 3 result.
inline Eigen::Vector3d at(const take::Rows3d& P, int J, int f, int j) { return P.row(f * J + j).transpose(); }

}  // namespace marionette::take_testing
