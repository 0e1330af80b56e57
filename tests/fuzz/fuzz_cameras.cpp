// fuzz_cameras.cpp -- libFuzzer target for the camera-set parser of the CLI
// (frontends/cli/cameras.cpp).  Any input must either parse or raise gcli::Error
// with a "name:line:col: message"; anything else (crash, other exception,
// sanitizer report) is a bug.  Parsed sets also go through the geometry helpers.
//
// Built with clang++ -fsanitize=fuzzer,address,undefined by `make fuzz-cameras`
// (mk/cli.mk); with -DGCUT_FUZZ_REPLAY it gets a main() that replays corpus
// files and folders, which `make test` runs.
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

#ifdef GCUT_FUZZ_REPLAY
#include <dirent.h>
#include <sys/stat.h>
#include <vector>

static int replay(const std::string &path) {
    struct stat st;
    if (stat(path.c_str(), &st) != 0) {
        std::fprintf(stderr, "cannot open %s\n", path.c_str());
        return 1;
    }
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path.c_str());
        if (!d) return 1;
        std::vector<std::string> names;
        while (struct dirent *e = readdir(d))
            if (e->d_name[0] != '.') names.push_back(path + "/" + e->d_name);
        closedir(d);
        int rc = 0;
        for (const std::string &n : names) rc |= replay(n);
        return rc;
    }
    std::string data = gcli::read_file(path);
    LLVMFuzzerTestOneInput(reinterpret_cast<const unsigned char *>(data.data()), data.size());
    return 0;
}

int main(int argc, char **argv) {
    int rc = 0, n = 0;
    for (int i = 1; i < argc; ++i, ++n) rc |= replay(argv[i]);
    if (rc == 0) std::printf("fuzz_cameras: replayed %d path(s) OK\n", n);
    return rc;
}
#endif
