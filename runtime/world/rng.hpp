// rng.hpp - the worlds' seeded random source (splitmix64) and the draws made from it: the
// noise, dropouts and flips of the sim and MuJoCo alike, so that a seed fixes every run.
#ifndef REACTC_WORLD_RNG_HPP
#define REACTC_WORLD_RNG_HPP

#include <cmath>
#include <cstdint>

namespace reactc_world {

// One stream: draws happen in a fixed order, so a seed fixes the trace.
class Rng {
public:
    explicit Rng(std::uint64_t seed = 0) : state_(seed) {}

    std::uint64_t next()
    {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }

    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

    // True with probability p (a dropout, a flip); draws nothing when p is 0, so noise-free
    // runs cost nothing.
    bool chance(double p) { return p > 0.0 && uniform() < p; }

    // A standard normal draw (Box-Muller, one of the pair): two uniforms, always two.
    double gaussian()
    {
        const double u1 = uniform(), u2 = uniform();
        return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(6.28318530717958647692 * u2);
    }

private:
    std::uint64_t state_;
};

}  // namespace reactc_world

#endif
