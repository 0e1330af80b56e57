// fuzz_cameras.cpp -- libFuzzer target for the camera-set parser of the CLI
// (frontends/cli/cameras.cpp).  Any input must either parse or raise gcli::Error
// with a "name:line:col: message"; anything else (crash, other exception,
// sanitizer report) is a bug.  Parsed sets also go through the geometry helpers.
//
// Fuzzed by scripts/ci-fuzz.sh (extra sources in fuzz_cameras.flags) or
// `make fuzz-cameras`; `make test` replays the corpus through
// tests/fuzz/regression_driver.c (mk/cli.mk: fuzz-cameras-replay).
#include "cameras.hpp"
#include "cli_util.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size) {
    std::string text(reinterpret_cast<const char *>(data), size);
    try {
        gcli::CameraSet cs = gcli::parse_cameras(text, "fuzz", "");
        if (cs.views.empty() || cs.reference < 0 || cs.reference >= (int)cs.views.size()) std::abort();
        Eigen::Matrix4d Q = gcli::matching_space_disparity(cs.views[cs.reference], 0, 1, 0, 1, 0.1, 0.01);
        for (const gcli::CameraView &v : cs.views) {
            Eigen::Matrix3d K, R;
            Eigen::Vector3d t;
            gcli::decompose_krt(v.P, &K, &R, &t);
            (void)gcli::camera_centre(v.P);
            (void)gcli::view_map(v, Q);
            (void)gcli::project(v.P, Eigen::Vector3d(0.1, 0.2, 1.0));
        }
    } catch (const gcli::Error &e) {
        // The message must carry a position: "fuzz:<line>:<col>: ".
        int line = 0, col = 0;
        if (std::sscanf(e.what(), "fuzz:%d:%d: ", &line, &col) != 2 || line < 1 || col < 1) std::abort();
    }
    return 0;
}
