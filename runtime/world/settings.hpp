// settings.hpp - the one `--settings` writer of the worlds: a JSON array with one
// {"key", "kind", "value", "default", "min", "max", "unit", "meaning"} per key (a string key
// has no default or range), "value" being the key's value once --scenario and --set apply.
// Every world lists its keys through it, so that `reactc sweep` and `--settings` read one
// format whatever the backend.
#ifndef REACTC_WORLD_SETTINGS_HPP
#define REACTC_WORLD_SETTINGS_HPP

#include <cstdio>
#include <string>

namespace reactc_world {

class SettingsWriter {
public:
    // Starts the array on f.
    explicit SettingsWriter(std::FILE* f);

    // A real or int key (kind "real", "int").
    void number(const std::string& key, const char* kind, double value, double def, double lo, double hi,
                const char* unit, const std::string& meaning);

    // A bool key: its value true or false, its default and range as numbers (0 .. 1).
    void flag(const std::string& key, bool value, double def, const char* unit, const std::string& meaning);

    // A string key.
    void text(const std::string& key, const std::string& value, const char* unit, const std::string& meaning);

    // Ends the array (no newline after it); 0, or negative when a write failed.
    int close();

private:
    void head(const std::string& key, const char* kind);
    void range(double def, double lo, double hi);
    void tail(const char* unit, const std::string& meaning);
    std::FILE* f_;
    const char* sep_ = "";
};

// v as a message or a report shows it: the shortest of %.15g and %.17g that reads back as v
// (rt_value_format_short, the runtime's one such printer).
std::string number_text(double v);

}  // namespace reactc_world

#endif
