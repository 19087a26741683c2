#pragma once
// Checks of the numbers given on the command line, shared by every subcommand: a value out of range or not
// finite (nan, inf) is a parse error naming the flag (exit status 2). CLI::Range alone lets NaN through (both
// of its comparisons are false), so real-valued flags use finite() or finite_range().
#include <CLI/CLI.hpp>
#include <cmath>
#include <sstream>
#include <string>

namespace mcrsim::app {

// A finite real number in [lo, hi].
inline CLI::Validator finite_range(double lo, double hi) {
  std::ostringstream description;
  description << "FINITE in [" << lo << " - " << hi << "]";
  return CLI::Validator(
      [lo, hi](std::string& input) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(input, value)) return "expected a number, got '" + input + "'";
        if (!std::isfinite(value)) return "expected a finite number, got '" + input + "'";
        if (value < lo || value > hi) {
          std::ostringstream s;
          s << "expected a value in [" << lo << ", " << hi << "], got " << input;
          return s.str();
        }
        return {};
      },
      description.str());
}

// A finite real number of any size.
inline CLI::Validator finite() { return finite_range(-HUGE_VAL, HUGE_VAL).description("FINITE"); }

// A finite real number above zero, at most `hi`.
inline CLI::Validator positive(double hi = HUGE_VAL) {
  std::ostringstream description;
  description << "FINITE in (0 - " << hi << "]";
  return CLI::Validator(
      [hi](std::string& input) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(input, value)) return "expected a number, got '" + input + "'";
        if (!std::isfinite(value)) return "expected a finite number, got '" + input + "'";
        if (!(value > 0.0) || value > hi) {
          std::ostringstream s;
          s << "expected a value above 0 and at most " << hi << ", got " << input;
          return s.str();
        }
        return {};
      },
      description.str());
}

}  // namespace mcrsim::app
