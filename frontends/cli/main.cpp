// main.cpp -- the `gcut` command-line tool: dispatch to the subcommands.
//
//   gcut maxflow FILE.max [--cut OUT]         DIMACS max-flow
//   gcut run SPEC NAME=PATH ... -o OUT        run an energy spec (.gce)
//   gcut check SPEC / gcut describe SPEC      lint / list inputs and parameters
//   gcut convert IN OUT / gcut info FILE      image and volume I/O
//   gcut cameras FILE                         parse a camera set, print its matrices
//
// Every failure prints one message "gcut <cmd>: <message>" on stderr and exits
// non-zero (1 = run-time failure, 2 = bad command line); see docs/cli.md.
#include "cli_util.hpp"
#include "commands.hpp"

#include <cstring>
#include <exception>
#include <iostream>
#include <new>

extern "C" {
#include "gcut.h"
}

namespace {

const char *const USAGE =
    "usage: gcut <command> [arguments]\n"
    "commands:\n"
    "  maxflow FILE.max [--cut OUT]           solve a DIMACS max-flow problem\n"
    "  run SPEC [NAME=PATH ...] [--set P=V ...] -o OUT [--vis OUT.png] [--mask OUT]\n"
    "                                         run an energy spec on named inputs\n"
    "  check SPEC                             parse and check a spec, run nothing\n"
    "  describe SPEC                          list a spec's inputs, parameters, outputs\n"
    "  convert IN OUT [--scale S] [--colormap] copy an image/volume between formats\n"
    "  info FILE                              size, channels and value range of a file\n"
    "  roy CAMERAS -o OUT.pfm [--depths N --near Z --far Z | --box ...]\n"
    "                                         Roy-Cox n-view stereo, any camera geometry\n"
    "  compare EST TRUTH [--mask M] [--est-scale S] [--truth-scale T]\n"
    "                                         % of pixels off by more than 1 (Middlebury)\n"
    "  cameras FILE [--project X Y Z]        parse a camera set, print its geometry\n"
    "  help [COMMAND]                         this text, or a command's usage\n"
    "  --version                              gcut and libgcut versions\n"
    "Main options only: `gcut help COMMAND` lists all of a command's options.\n"
    "Exit status: 0 success, 1 failure (message on stderr), 2 bad command line.\n";

struct Cmd {
    const char *name;
    int (*fn)(const gcli::Args &);
    const char *const *usage;
};

const Cmd COMMANDS[] = {
    {"maxflow", gcli::cmd_maxflow, &gcli::MAXFLOW_USAGE},
    {"run", gcli::cmd_run, &gcli::RUN_USAGE},
    {"check", gcli::cmd_check, &gcli::RUN_USAGE},
    {"describe", gcli::cmd_describe, &gcli::RUN_USAGE},
    {"convert", gcli::cmd_convert, &gcli::CONVERT_USAGE},
    {"info", gcli::cmd_info, &gcli::CONVERT_USAGE},
    {"roy", gcli::cmd_roy, &gcli::ROY_USAGE},
    {"compare", gcli::cmd_compare, &gcli::COMPARE_USAGE},
    {"cameras", gcli::cmd_cameras, &gcli::CAMERAS_USAGE},
};

const Cmd *find(const std::string &name) {
    for (const Cmd &c : COMMANDS)
        if (name == c.name) return &c;
    return nullptr;
}

} // namespace

int main(int argc, char **argv) {
    std::ios::sync_with_stdio(true);
    if (argc < 2) {
        std::cerr << USAGE;
        return gcli::EXIT_USAGE;
    }
    std::string name = argv[1];
    if (name == "--version" || name == "version") {
        std::cout << "gcut " << GCUT_VERSION_STRING << " (libgcut " << gcut_version_string()
                  << ", " << gcut_index_bits() << "-bit index)\n";
        return 0;
    }
    if (name == "help" || name == "--help" || name == "-h") {
        if (argc > 2) {
            const Cmd *c = find(argv[2]);
            if (!c) {
                std::cerr << "gcut help: unknown command '" << argv[2] << "'\n";
                return gcli::EXIT_USAGE;
            }
            std::cout << *c->usage;
        } else {
            std::cout << USAGE;
        }
        return 0;
    }
    const Cmd *c = find(name);
    if (!c) {
        std::cerr << "gcut: unknown command '" << name << "' (try 'gcut help')\n";
        return gcli::EXIT_USAGE;
    }
    gcli::Args args(argv + 2, argv + argc);
    try {
        return c->fn(args);
    } catch (const gcli::Error &e) {
        std::cerr << "gcut " << name << ": " << e.what() << "\n";
        return e.code;
    } catch (const std::bad_alloc &) {
        std::cerr << "gcut " << name << ": out of memory\n";
        return gcli::EXIT_FAIL;
    } catch (const std::exception &e) {
        std::cerr << "gcut " << name << ": " << e.what() << "\n";
        return gcli::EXIT_FAIL;
    }
}
