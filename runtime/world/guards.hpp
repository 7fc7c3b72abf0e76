// guards.hpp - the checked conversions the worlds make from a scenario's doubles: a double
// out of an integer type's range converted to it is undefined behaviour (on x86, INT_MIN),
// which -fsanitize=float-cast-overflow catches and these never do.
#ifndef REACTC_WORLD_GUARDS_HPP
#define REACTC_WORLD_GUARDS_HPP

#include <climits>
#include <cmath>
#include <cstdint>
#include <string>

namespace reactc_world {

// The largest seed: every integer up to 2^53 is a double exactly.
constexpr double kSeedLimit = 9007199254740992.0;

// The periods that fit in `seconds` (rounded up, within 1e-9 of a whole period), as a long:
// 0 for a negative or NaN time, LONG_MAX past it (sim.max_time = 1e300 or inf).
inline long periods_in(double seconds, double period)
{
    const double periods = std::ceil(seconds / period - 1e-9);
    if (!(periods > 0))
        return 0;
    return periods < static_cast<double>(LONG_MAX) ? static_cast<long>(periods) : LONG_MAX;  // 2^63 exactly
}

// A seed in [0, kSeedLimit] as the integer it is (a value out of the range as 0: the key's
// range check refuses it first).
inline std::uint64_t seed_bits(double seed)
{
    return seed >= 0 && seed <= kSeedLimit ? static_cast<std::uint64_t>(seed) : 0;
}

// "" or why an integer key's text does not read as the integer it says: a decimal integer
// past 2^53 ("9007199254740993") rounds to another double, which would be taken silently.
inline std::string inexact_integer(const std::string& text, double value)
{
    std::string digits;
    for (char c : text)
        if (c != '_' && c != '+')
            digits += c;
    const bool negative = !digits.empty() && digits[0] == '-';
    if (negative)
        digits.erase(0, 1);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || std::fabs(value) < kSeedLimit)
        return "";
    char exact[64];
    std::snprintf(exact, sizeof exact, "%.0f", std::fabs(value));
    while (digits.size() > 1 && digits[0] == '0')
        digits.erase(0, 1);
    if (digits == exact)
        return "";
    return "'" + text + "' is not exact as a double (the nearest is " + (negative ? "-" : "") + exact +
           "): integers past 2^53 are not all doubles";
}

}  // namespace reactc_world

#endif
