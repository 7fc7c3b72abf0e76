// toml.cpp - the one TOML-subset reader of the worlds' scenario files.
#include "toml.hpp"

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace reactc_world {

const char* const kTomlNumbers = "the sim's TOML subset takes decimal numbers: 2, -0.5, 1_000, 6.02e23, inf";
const char* const kTomlStrings =
    "the sim's TOML subset takes one-line strings: \"...\" with TOML's escapes, or '...'";

std::string trim(const std::string& s)
{
    const char* space = " \t\r\n";
    const std::size_t a = s.find_first_not_of(space);
    if (a == std::string::npos)
        return "";
    const std::size_t b = s.find_last_not_of(space);
    return s.substr(a, b - a + 1);
}

namespace {

bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

// TOML's digit run at i: digits with single '_' between two digits; its end, or npos.
std::size_t toml_digits(const std::string& t, std::size_t i)
{
    if (i >= t.size() || !is_digit(t[i]))
        return std::string::npos;
    while (i < t.size() &&
           (is_digit(t[i]) || (t[i] == '_' && i + 1 < t.size() && is_digit(t[i + 1]))))
        i++;
    return i;
}

// A TOML decimal integer or float (1, +2, 1_000, 0.5, -3e-2, 6.02E23, inf, -inf, nan):
// no leading zeros, a digit on both sides of '.', '_' only between digits.
bool toml_number_syntax(const std::string& t)
{
    std::size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
    if (t.compare(i, std::string::npos, "inf") == 0 || t.compare(i, std::string::npos, "nan") == 0)
        return true;
    const std::size_t start = i;
    i = toml_digits(t, i);
    if (i == std::string::npos || (t[start] == '0' && i - start > 1))
        return false;
    if (i < t.size() && t[i] == '.')
        i = toml_digits(t, i + 1);
    if (i != std::string::npos && i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
        i++;
        if (i < t.size() && (t[i] == '+' || t[i] == '-'))
            i++;
        i = toml_digits(t, i);
    }
    return i == t.size();
}

// A number as TOML reads it (a double: integers too); a decimal past the double range is
// rounded to +-inf or 0, as Python's tomllib does.
bool number_of(const std::string& text, double& out)
{
    if (!toml_number_syntax(text))
        return false;
    std::string plain;
    for (char c : text)
        if (c != '_')
            plain += c;
    out = std::strtod(plain.c_str(), nullptr);
    return true;
}

// Append code point cp as UTF-8; false if it is not a Unicode scalar value.
bool append_utf8(std::string& out, unsigned long cp)
{
    if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
        return false;
    if (cp < 0x80) {
        out += static_cast<char>(cp);
    } else if (cp < 0x800) {
        out += static_cast<char>(0xC0 | (cp >> 6));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += static_cast<char>(0xE0 | (cp >> 12));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (cp >> 18));
        out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    }
    return true;
}

// TOML forbids control characters other than tab inside a string.
bool toml_control(char c)
{
    const unsigned char u = static_cast<unsigned char>(c);
    return (u < 0x20 && u != '\t') || u == 0x7F;
}

// The escape after a backslash at text[i] (\b \t \n \f \r \" \\ \uXXXX \UXXXXXXXX); advances i.
bool parse_escape(const std::string& text, std::size_t& i, std::string& out)
{
    static const char from[] = "btnfr\"\\", to[] = "\b\t\n\f\r\"\\";
    const char c = text[++i];
    if (const char* hit = c != '\0' ? std::strchr(from, c) : nullptr) {
        out += to[hit - from];
        return true;
    }
    const std::size_t n = c == 'u' ? 4 : c == 'U' ? 8 : 0;
    if (n == 0 || i + n >= text.size())
        return false;
    unsigned long cp = 0;
    for (std::size_t k = 1; k <= n; k++) {
        const char h = text[i + k];
        if (!std::isxdigit(static_cast<unsigned char>(h)))
            return false;
        cp = cp * 16 + static_cast<unsigned long>(std::isdigit(static_cast<unsigned char>(h))
                                                      ? h - '0'
                                                      : (h | 0x20) - 'a' + 10);
    }
    i += n;
    return append_utf8(out, cp);
}

// A TOML one-line string, nothing after its closing quote: basic ("...", with TOML's
// escapes) or literal ('...', taken as written).
bool string_of(const std::string& text, std::string& out)
{
    if (text.size() < 2 || (text[0] != '"' && text[0] != '\''))
        return false;
    const char quote = text[0];
    if (text.compare(0, 3, std::string(3, quote)) == 0)
        return false;  // a multi-line string: not part of the subset
    out.clear();
    for (std::size_t i = 1; i < text.size(); i++) {
        const char c = text[i];
        if (c == quote)
            return i + 1 == text.size();
        if (toml_control(c))
            return false;
        if (c == '\\' && quote == '"') {
            if (!parse_escape(text, i, out))
                return false;
        } else {
            out += c;
        }
    }
    return false;
}

// The line without its `#` comment (a `#` inside a "basic" or 'literal' string does not count).
std::string strip_comment(const std::string& line)
{
    char quote = 0;
    for (std::size_t i = 0; i < line.size(); i++) {
        if (quote == '"' && line[i] == '\\')
            i++;
        else if (quote == 0 && (line[i] == '"' || line[i] == '\''))
            quote = line[i];
        else if (line[i] == quote)
            quote = 0;
        else if (line[i] == '#' && quote == 0)
            return line.substr(0, i);
    }
    return line;
}

// A dotted TOML key of bare parts ([A-Za-z0-9_-]+, space allowed around the dots) as the
// table spells it ("robot . init.x" is robot.init.x); false for anything else (quoted keys).
bool normalize_key(const std::string& key, std::string& out)
{
    out.clear();
    std::size_t start = 0;
    for (;;) {
        const std::size_t dot = key.find('.', start);
        const std::size_t len = dot == std::string::npos ? dot : dot - start;
        const std::string part = trim(key.substr(start, len));
        if (part.empty())
            return false;
        for (char c : part)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
                return false;
        out += part;
        if (dot == std::string::npos)
            return true;
        out += '.';
        start = dot + 1;
    }
}


// The next line of f without its "\n": 1, 0 at the end, -1 a read error (errno says it).
// getc, not std::getline, so that an error is told from the end of the file.
int next_line(std::FILE* f, std::string& line)
{
    int c;
    line.clear();
    while ((c = std::getc(f)) != EOF && c != '\n')
        line += static_cast<char>(c);
    if (c == EOF && std::ferror(f))
        return -1;
    return c == EOF && line.empty() ? 0 : 1;
}

std::string cannot_read(const char* path, int error)
{
    return std::string(path) + ": cannot read scenario: " + std::strerror(error);
}

// One line's key and value; "" or why the line is not KEY = VALUE.
std::string split_line(const std::string& line, std::string& key, std::string& value)
{
    if (line[0] == '[')
        return "tables are not in the sim's TOML subset; write flat dotted keys (cylinder.y = 0.06)";
    const std::size_t eq = line.find('=');
    if (eq == std::string::npos)
        return "expected KEY = VALUE, got '" + line + "'";
    value = trim(line.substr(eq + 1));
    if (!normalize_key(trim(line.substr(0, eq)), key))
        return "bad key '" + trim(line.substr(0, eq)) +
               "' (the sim's TOML subset takes dotted bare keys: letters, digits, _ and -)";
    if (value.empty())
        return "missing value for " + key;
    return "";
}

}  // namespace

bool toml_number(const std::string& text, double& out)
{
    return number_of(text, out);
}

bool toml_string(const std::string& text, std::string& out)
{
    return string_of(text, out);
}

bool toml_quoted(const std::string& text)
{
    return !text.empty() && (text[0] == '"' || text[0] == '\'');
}

std::string read_toml(const char* path, const TomlVisit& visit)
{
    std::FILE* f = std::fopen(path, "r");
    if (f == nullptr)
        return cannot_read(path, errno);
    std::vector<std::string> seen;
    std::vector<int> seen_line;
    std::string raw, why;
    int line_no = 0, rc;
    while (why.empty() && (rc = next_line(f, raw)) > 0) {
        line_no++;
        const std::string where = std::string(path) + ":" + std::to_string(line_no) + ": ";
        const std::string line = trim(strip_comment(raw));
        std::string key, value;
        if (line.empty())
            continue;
        why = split_line(line, key, value);
        for (std::size_t i = 0; why.empty() && i < seen.size(); i++)
            if (seen[i] == key)
                why = key + " is set twice (first on line " + std::to_string(seen_line[i]) + ")";
        if (why.empty()) {
            seen.push_back(key);
            seen_line.push_back(line_no);
            why = visit(key, value);
        }
        if (!why.empty())
            why = where + why;
    }
    if (why.empty() && rc < 0)  // a directory reads as EISDIR, /proc/self/mem as EIO
        why = cannot_read(path, errno);
    std::fclose(f);
    return why;
}

}  // namespace reactc_world
