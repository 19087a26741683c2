#pragma once
// Contact candidates of rod segments against walls given as a WallField: the same probes along the axis as
// CollisionMesh::proximity (ProximityOptions::max_sample_spacing apart, a shared node probed once), each the
// nearest wall point, at the interpolated distance along the normalised gradient. One candidate per probe: a
// second wall within reach of the same probe (the far side of a lumen narrower than the rod's reach) is not seen,
// so this suits vessels, whose lumen is wider than that.
#include <span>
#include <vector>

#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/wall_field.hpp"

namespace mcrsim {

// ContactCandidate::triangle of a candidate found in a field.
inline constexpr int kFieldWall = -3;

void field_proximity(const WallField& field, std::span<const RodSegment> segments, const ProximityOptions& options,
                     std::vector<ContactCandidate>& out);

}  // namespace mcrsim
