#pragma once
// Range checks for numeric options (ServiceOptions::add(...)->check(...)), applied to the command
// line and the YAML file alike. CLI11 2.1's PositiveNumber/NonNegativeNumber are ranges up to
// DBL_MAX and print it in full (300 digits) in their error: these say "must be > 0, got -5".
#include <string>

#include <CLI/CLI.hpp>

namespace exo::service {

// value >= minimum (or > minimum when `strict`), the value read as a double.
inline CLI::Validator at_least(double minimum, bool strict = false) {
  const std::string bound = (strict ? "> " : ">= ") + CLI::detail::to_string(minimum);
  return CLI::Validator(
      [minimum, strict, bound](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "not a number: " + text;
        const bool ok = strict ? value > minimum : value >= minimum;
        return ok ? std::string() : "must be " + bound + ", got " + text;
      },
      bound);
}
inline CLI::Validator positive() { return at_least(0.0, true); }
inline CLI::Validator non_negative() { return at_least(0.0); }

}  // namespace exo::service
