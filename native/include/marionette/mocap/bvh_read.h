#pragma once
// Read a BVH file (Biovision hierarchy) into a take.
//
// HIERARCHY with one or several ROOTs, JOINT, End Site, OFFSET, CHANNELS of any
// count (0 to 6) and order, then MOTION, Frames: and Frame Time: and one line of
// numbers per frame. Any whitespace, CRLF or LF. The file is read in chunks and
// the numbers go straight into take.motion, so reading needs about the motion's
// size in memory (8 bytes a number), not the file's.
//
// Anything malformed throws invalid_input naming "name:line:" and what was
// expected: a truncated file or fewer frames than Frames says, a frame with more
// or fewer numbers than the channels, a non-number, NaN or infinity, an unknown
// keyword, a duplicate joint name, zero frames, a bad channel name, a missing
// brace.
#include <istream>
#include <string>

#include "marionette/mocap/take.h"

namespace marionette {

//   in               the BVH text
//   name_for_errors  what errors call the stream ("walk.bvh")
take bvh_read(std::istream& in, const std::string& name_for_errors);

// The file at `path` (errors name it as given).
take bvh_read(const std::string& path);

}  // namespace marionette
