// commands.hpp -- the gcut subcommands (one function each, argv after the name).
#ifndef GCUT_CLI_COMMANDS_HPP
#define GCUT_CLI_COMMANDS_HPP

#include <string>
#include <vector>

namespace gcli {

using Args = std::vector<std::string>;

int cmd_maxflow(const Args &a);
int cmd_run(const Args &a);
int cmd_check(const Args &a);
int cmd_describe(const Args &a);
int cmd_convert(const Args &a);
int cmd_info(const Args &a);
int cmd_cameras(const Args &a);
int cmd_compare(const Args &a);
int cmd_roy(const Args &a);

extern const char *const MAXFLOW_USAGE;
extern const char *const RUN_USAGE;
extern const char *const CONVERT_USAGE;
extern const char *const CAMERAS_USAGE;
extern const char *const COMPARE_USAGE;
extern const char *const ROY_USAGE;

} // namespace gcli

#endif
