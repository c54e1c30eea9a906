#pragma once
// Read an Acclaim skeleton (ASF) and, optionally, its motion (AMC), the format of
// CMU's motion-capture database, into a take (take.h).
//
// One joint per ASF bone plus "root", parents before children (depth first, in
// :hierarchy order). A bone's joint sits at its parent's tip:
//   offsets.row(j)    the parent bone's unit direction * length; children of root: 0
//                     (they start where the root is); root: the ASF root `position`
//   end_sites.row(j)  a leaf bone's own direction * length; NaN for the others and root
//   axes.row(j)       C_j from `axis ax ay az ORDER`: the angles about X, Y and Z applied
//                     in ORDER, so "XYZ" is C = Rz * Ry * Rx (X first); root: identity
//   channels          a dof "rx ry rz" is M = Rz * Ry * Rx (rx first), stored in take
//                     order Zrotation Yrotation Xrotation (the AMC values permuted to
//                     match); the root `order TX TY TZ RX RY RZ` gives Xposition
//                     Yposition Zposition then Zrotation Yrotation Xrotation. Bones with
//                     no dof have no channels.
// So local_j = T(offset_j) * C_j * M_j * C_j^-1, the Acclaim convention with the bone
// rotation in the bone's own axes. Lengths stay in file units (the ASF `length` unit
// is not applied: the take keeps the file's units); directions are normalised.
// Angles are stored in degrees: the ASF's values follow its `:units angle`, the AMC's
// its :DEGREES / :RADIANS line (else the ASF's unit). The root `orientation` is the
// rest value the AMC's root rotation replaces; it must be 0 when the root has no
// rotation channels (a fixed rest turn has no place in a take). Limits, mass, id,
// bodymass and cofmass are read (checked) and not stored.
//
// AMC has no frame rate: frame_time defaults to 1/120 s, the rate of CMU's captures;
// pass the right one for other sources. With no AMC (amc == nullptr) the take has
// the skeleton and zero frames. Frames must be numbered consecutively and give one
// line for every bone with dof.
//
// Bad input throws marionette::invalid_input naming the file and line ("walk.amc:12:
// ..."): truncated files, a dof count that disagrees with an AMC line, non-numbers,
// NaN or infinite values (limits may be +-inf), unknown keywords or sections,
// duplicate bone names, zero frames, an AMC line naming a bone the ASF lacks, a
// :hierarchy naming unknown bones or making a cycle, bones missing from it.
//
//   asf, amc            the two streams (amc may be null)
//   asf_name, amc_name  the names the errors give them
//   frame_time          seconds between frames, > 0
#include <iosfwd>
#include <string>

#include "marionette/mocap/take.h"

namespace marionette {

take asf_read(std::istream& asf, std::istream* amc, const std::string& asf_name, const std::string& amc_name,
              double frame_time = 1.0 / 120.0);

// The same from files; amc_path empty: the skeleton alone. Errors name the paths as given.
take asf_read(const std::string& asf_path, const std::string& amc_path = {}, double frame_time = 1.0 / 120.0);

}  // namespace marionette
