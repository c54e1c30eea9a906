#include "marionette/mocap/take.h"

#include <cmath>
#include <string>
#include <unordered_set>

#include "marionette/error.h"

namespace marionette {

const char* channel_name(channel c) {
  static const char* const names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
  return names[int(c)];
}

void check_take(const take& t) {
  const std::size_t J = t.names.size();
  require(J >= 1, "take: no joints");
  const auto sizes = [&](std::size_t n, const char* what) {
    require(n == J, std::string("take: ") + what + " has " + std::to_string(n) + " entries for " +
                        std::to_string(J) + " joints");
  };
  sizes(t.parents.size(), "parents");
  sizes(std::size_t(t.offsets.rows()), "offsets");
  sizes(std::size_t(t.end_sites.rows()), "end_sites");
  sizes(t.channels.size(), "channels");
  sizes(t.channel_start.size(), "channel_start");
  sizes(std::size_t(t.axes.rows()), "axes");
  std::unordered_set<std::string> seen;
  int column = 0;
  for (std::size_t j = 0; j < J; ++j) {
    const std::string& n = t.names[j];
    const std::string joint = "take: joint " + std::to_string(j) + " ('" + n + "')";
    require(!n.empty() && n.find_first_of("\r\n") == std::string::npos,
            "take: joint " + std::to_string(j) + " has an empty or multi-line name");
    require(seen.insert(n).second, joint + ": duplicate name");
    require(t.parents[j] >= -1 && t.parents[j] < int(j),
            joint + ": parent " + std::to_string(t.parents[j]) + " does not come before it");
    require(t.offsets.row(j).allFinite(), joint + ": offset is not finite");
    require(t.end_sites.row(j).allFinite() || t.end_sites.row(j).array().isNaN().all(),
            joint + ": end_site must be finite or all NaN");
    require(t.axes.row(j).allFinite() && std::abs(t.axes.row(j).norm() - 1) < 1e-6,
            joint + ": axis is not a unit quaternion");
    require(t.channels[j].size() <= 6, joint + ": more than 6 channels");
    unsigned mask = 0;
    for (channel c : t.channels[j]) {
      require(unsigned(c) < 6u, joint + ": bad channel");
      require(!(mask & (1u << int(c))), joint + ": channel " + channel_name(c) + " twice");
      mask |= 1u << int(c);
    }
    require(t.channel_start[j] == column, joint + ": channel_start is " + std::to_string(t.channel_start[j]) +
                                              ", expected " + std::to_string(column) +
                                              " (the channel counts of the joints before it)");
    column += int(t.channels[j].size());
  }
  require(t.motion.cols() == column, "take: motion has " + std::to_string(t.motion.cols()) +
                                         " columns, the joints have " + std::to_string(column) + " channels");
  require(t.motion.rows() >= 1, "take: motion has no frames");
  require(std::isfinite(t.frame_time) && t.frame_time > 0, "take: frame_time must be positive and finite");
  for (Eigen::Index f = 0; f < t.motion.rows(); ++f)
    require(t.motion.row(f).allFinite(), "take: motion frame " + std::to_string(f) + " is not finite");
}

}  // namespace marionette
