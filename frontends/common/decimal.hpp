// decimal.hpp -- the number syntax of the command lines of gcut and gcut-stream,
// the same as the spec parameters' (libgc/src/spec_api.c): [+-]digits[.digits]
// [(e|E)[+-]digits], finite, nothing around it.  strtod alone would also read hex
// ("0x10" = 16), inf, nan, leading blanks and overflow to inf.
#ifndef GCUT_FRONTENDS_DECIMAL_HPP
#define GCUT_FRONTENDS_DECIMAL_HPP

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

namespace gcut_fe {

inline bool parse_decimal(const std::string &v, double *out)
{
    size_t k = 0, digits = 0;
    auto digit = [&](size_t i) { return i < v.size() && v[i] >= '0' && v[i] <= '9'; };
    if (k < v.size() && (v[k] == '+' || v[k] == '-')) k++;
    while (digit(k)) { k++; digits++; }
    if (k < v.size() && v[k] == '.') { k++; while (digit(k)) { k++; digits++; } }
    if (digits == 0) return false;
    if (k < v.size() && (v[k] == 'e' || v[k] == 'E')) {
        k++;
        if (k < v.size() && (v[k] == '+' || v[k] == '-')) k++;
        if (!digit(k)) return false;
        while (digit(k)) k++;
    }
    if (k != v.size()) return false;
    char *end = nullptr;
    errno = 0;
    double d = std::strtod(v.c_str(), &end);
    if (*end != '\0' || errno == ERANGE || !std::isfinite(d)) return false;
    *out = d;
    return true;
}

}  // namespace gcut_fe

#endif
