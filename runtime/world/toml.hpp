// toml.hpp - the one TOML-subset reader of the worlds' scenario files (runtime/sim/README.md,
// "Scenario files"): flat `dotted.key = value` lines, `#` comments, decimal numbers, true and
// false, one-line strings; tests/sim/test_scenario_toml.py holds it to Python's tomllib.
#ifndef REACTC_WORLD_TOML_HPP
#define REACTC_WORLD_TOML_HPP

#include <functional>
#include <string>

namespace reactc_world {

// What the reader takes of TOML, in the words its errors use.
extern const char* const kTomlNumbers;
extern const char* const kTomlStrings;

// A number as TOML reads it (a double: integers too; 1_000, 6.02e23, inf, nan; no leading
// zeros, a digit on both sides of '.'); a decimal past the double range rounds to +-inf or 0,
// as tomllib does. false if text is not a TOML decimal number.
bool toml_number(const std::string& text, double& out);

// A TOML one-line string and nothing after it: basic ("...", with TOML's escapes) or
// literal ('...', as written). false if text is not one.
bool toml_string(const std::string& text, std::string& out);

// Whether text starts as a string would (a quote).
bool toml_quoted(const std::string& text);

// s without blanks (space, tab, CR, LF) at either end.
std::string trim(const std::string& s);

// One `key = value` of a file: the key as the table spells it (dotted bare parts, blanks
// around the dots dropped) and the value's TOML text (trimmed, its comment dropped).
// Returns "" or why the value is refused (the reader puts "FILE:LINE: " before it).
using TomlVisit = std::function<std::string(const std::string& key, const std::string& value)>;

// Read the file at path, calling visit for each key in order; "" or the first error as
// "FILE:LINE: why" (a table header, a line that is not KEY = VALUE, a bad key, a key given
// twice, a value visit refuses) or "FILE: cannot read scenario: OS REASON" (a directory,
// no permission, a read error such as EIO or /proc/self/mem's).
std::string read_toml(const char* path, const TomlVisit& visit);

}  // namespace reactc_world

#endif
