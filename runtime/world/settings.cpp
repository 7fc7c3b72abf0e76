// settings.cpp - the one `--settings` writer of the worlds.
#include "settings.hpp"

#include "rt.h"
#include "rt_report.h"
#include "rt_value.h"

namespace reactc_world {

SettingsWriter::SettingsWriter(std::FILE* f) : f_(f)
{
    std::fputc('[', f_);
}

void SettingsWriter::head(const std::string& key, const char* kind)
{
    std::fprintf(f_, "%s\n  {\"key\": ", sep_);
    rt_report_json_string(f_, key.c_str());
    std::fprintf(f_, ", \"kind\": \"%s\", \"value\": ", kind);
    sep_ = ",";
}

void SettingsWriter::range(double def, double lo, double hi)
{
    std::fputs(", \"default\": ", f_);
    rt_report_json_number(f_, def);
    std::fputs(", \"min\": ", f_);
    rt_report_json_number(f_, lo);
    std::fputs(", \"max\": ", f_);
    rt_report_json_number(f_, hi);
}

void SettingsWriter::tail(const char* unit, const std::string& meaning)
{
    std::fputs(", \"unit\": ", f_);
    rt_report_json_string(f_, unit);
    std::fputs(", \"meaning\": ", f_);
    rt_report_json_string(f_, meaning.c_str());
    std::fputc('}', f_);
}

void SettingsWriter::number(const std::string& key, const char* kind, double value, double def, double lo,
                            double hi, const char* unit, const std::string& meaning)
{
    head(key, kind);
    rt_report_json_number(f_, value);
    range(def, lo, hi);
    tail(unit, meaning);
}

void SettingsWriter::flag(const std::string& key, bool value, double def, const char* unit,
                          const std::string& meaning)
{
    head(key, "bool");
    std::fputs(value ? "true" : "false", f_);
    range(def, 0, 1);
    tail(unit, meaning);
}

void SettingsWriter::text(const std::string& key, const std::string& value, const char* unit,
                          const std::string& meaning)
{
    head(key, "string");
    rt_report_json_string(f_, value.c_str());
    tail(unit, meaning);
}

int SettingsWriter::close()
{
    std::fputs("\n]", f_);
    return std::ferror(f_) ? RT_ERR_USAGE : RT_OK;
}

std::string number_text(double v)
{
    char text[RT_VALUE_TEXT_MAX];
    rt_value_format_short(text, v);
    return text;
}

}  // namespace reactc_world
