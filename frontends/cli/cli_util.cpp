// cli_util.cpp -- small helpers shared by the gcut subcommands.
#include "cli_util.hpp"
#include "../common/decimal.hpp"

#include <cerrno>
#include <sys/stat.h>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace gcli {

std::string fmt_number(double v) {
    char buf[64];
    if (std::isnan(v)) return "nan";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    if (v == std::floor(v) && std::fabs(v) < 9.007199254740992e15) {
        std::snprintf(buf, sizeof buf, "%.17g", v); // exact for integers
        return buf;
    }
    // Shortest representation that reads back to the same double.
    for (int prec = 6; prec <= 17; ++prec) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

std::string fmt_seconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", s);
    return buf;
}

std::string read_file(const std::string &path) {
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error("cannot open '" + path + "': " + std::strerror(errno));
    std::string out;
    char buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) out.append(buf, n);
    bool bad = std::ferror(f) != 0;
    int e = errno;
    std::fclose(f);
    if (bad) throw Error("cannot read '" + path + "': " + std::strerror(e));
    return out;
}

// Writes data to path.  A regular file (or a new one) is written next to it as
// path.partial and renamed over it only when complete, so a full disk leaves the
// old file (or none), not a truncated one; devices, pipes and symlinks are
// written in place.  The error names the failing call's errno (fclose's too:
// buffered data reaches the disk there).
void write_file(const std::string &path, const std::string &data) {
    struct stat st;
    bool direct = lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
    std::string tmp = direct ? path : path + ".partial";
    std::FILE *f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw Error("cannot write '" + path + "': " + std::strerror(errno));
    errno = 0;
    size_t n = std::fwrite(data.data(), 1, data.size(), f);
    int e = n != data.size() ? errno : 0;
    if (std::fflush(f) != 0 && e == 0) e = errno ? errno : EIO;
    if (std::fclose(f) != 0 && e == 0) e = errno ? errno : EIO;
    if (e == 0 && n != data.size()) e = EIO;
    if (e == 0 && !direct && std::rename(tmp.c_str(), path.c_str()) != 0) e = errno;
    if (e != 0) {
        if (!direct) std::remove(tmp.c_str());
        throw Error("cannot write '" + path + "': " + std::strerror(e));
    }
}

long parse_long(const std::string &opt, const std::string &v, long lo, long hi) {
    char *end = nullptr;
    errno = 0;
    long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || errno != 0)
        throw UsageError(opt + ": '" + v + "' is not an integer");
    if (x < lo || x > hi)
        throw UsageError(opt + ": " + v + " is out of range [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
    return x;
}

double parse_double(const std::string &opt, const std::string &v) {
    double x = 0;
    if (!gcut_fe::parse_decimal(v, &x)) throw UsageError(opt + ": '" + v + "' is not a number");
    return x;
}

std::string file_ext(const std::string &path) {
    std::string base = path.substr(path.find_last_of('/') == std::string::npos
                                       ? 0 : path.find_last_of('/') + 1);
    std::string low;
    for (char c : base) low += (char)std::tolower((unsigned char)c);
    if (low.size() > 7 && low.compare(low.size() - 7, 7, ".nii.gz") == 0) return "nii.gz";
    size_t dot = low.find_last_of('.');
    if (dot == std::string::npos) return "";
    return low.substr(dot + 1);
}

bool stderr_is_tty() { return isatty(2) != 0; }

} // namespace gcli
