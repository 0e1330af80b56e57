// cli_util.hpp -- small helpers shared by the gcut subcommands.
#ifndef GCUT_CLI_UTIL_HPP
#define GCUT_CLI_UTIL_HPP

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace gcli {

// Exit codes of every subcommand (docs/cli.md).
enum ExitCode {
    EXIT_OK_ = 0,
    EXIT_FAIL = 1,   // run-time failure: unreadable file, parse error, solver error
    EXIT_USAGE = 2   // bad command line: unknown option, missing argument
};

// A failure with a complete, user-facing message.  Thrown by helpers, caught in
// main(), printed once as "gcut <cmd>: <message>".
struct Error : std::runtime_error {
    int code;
    explicit Error(const std::string &m, int c = EXIT_FAIL) : std::runtime_error(m), code(c) {}
};
struct UsageError : Error {
    explicit UsageError(const std::string &m) : Error(m, EXIT_USAGE) {}
};

// Wall-clock seconds from a steady clock.
inline double now_seconds() {
    using namespace std::chrono;
    return duration<double>(steady_clock::now().time_since_epoch()).count();
}

// "%.17g" for integers it prints them exactly; shortest form otherwise.
std::string fmt_number(double v);
// Seconds with 6 significant digits ("%.6g").
std::string fmt_seconds(double s);

// Whole file into memory (throws Error naming the file).
std::string read_file(const std::string &path);
void write_file(const std::string &path, const std::string &data);

// Parsing of option values, with the option named in the error.
long parse_long(const std::string &opt, const std::string &v, long lo, long hi);
double parse_double(const std::string &opt, const std::string &v);

// Lower-case file extension without the dot ("png", "nii.gz" for .nii.gz).
std::string file_ext(const std::string &path);

bool stderr_is_tty();

} // namespace gcli

#endif
