#pragma once
// Patient-to-patient variation of the generated vessels, for domain randomisation: the lumen radii and the
// centerline geometry scaled about the anatomy's origin, within the adult ranges docs/anatomy.md cites.
#include <cstdint>
#include <string>

#include "mcrsim/anatomy/anatomy.hpp"

namespace mcrsim::anatomy {

struct Dimensions {
  double radius_scale = 1.0;  // every lumen radius, and the fillets where vessels join
  double length_scale = 1.0;  // every centerline point about the origin: the vessels' lengths and bends
  bool operator==(const Dimensions&) const = default;
};

struct DimensionRanges {
  double radius_min = 1.0, radius_max = 1.0;
  double length_min = 1.0, length_max = 1.0;
};

// The scales that keep every vessel of `name` within its cited adult diameter range, and +-10 % of its
// centerline geometry. The planar phantoms are machined parts: 1 and 1. Throws std::invalid_argument for an
// unknown name.
DimensionRanges dimension_ranges(const std::string& name);
// Whether the anatomy's dimensions vary (the vessels; not the planar phantoms).
bool is_variable(const std::string& name);

// Variant k of an anatomy's dimensions: k = 0 the nominal ones; k > 0 drawn uniformly within dimension_ranges by
// a generator seeded with k (the same numbers on every machine).
Dimensions dimension_variant(const std::string& name, std::uint64_t k);

// generate() with the given dimensions (the nominal ones give exactly generate(name, options)). Throws
// std::invalid_argument for dimensions outside dimension_ranges.
Anatomy generate(const std::string& name, const GeneratorOptions& options, const Dimensions& dimensions);

}  // namespace mcrsim::anatomy
