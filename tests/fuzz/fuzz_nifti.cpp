// fuzz_nifti.cpp -- libFuzzer target for the CLI's NIfTI-1 reader
// (frontends/cli/nifti.cpp, parse_nifti on uncompressed bytes).  Any input must
// either parse into a consistent volume or raise gcli::Error naming the input.
// Fuzzed by scripts/ci-fuzz.sh (fuzz_nifti.flags) or `make fuzz-nifti`; the corpus
// is replayed in `make test` (mk/cli.mk: fuzz-nifti-replay).
#include "cli_util.hpp"
#include "image_io.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size) {
    if (size > (1u << 22)) return 0;
    std::string bytes(reinterpret_cast<const char *>(data), size);
    try {
        gcli::Array a = gcli::parse_nifti(bytes, "fuzz.nii");
        if (a.w < 1 || a.h < 1 || a.d < 1 || a.c < 1 || a.data.size() != a.size()) std::abort();
        volatile double s = 0;
        for (float v : a.data) s = s + v; // touch every sample
        (void)s;
    } catch (const gcli::Error &e) {
        if (std::strncmp(e.what(), "fuzz.nii", 8) != 0) std::abort();
    }
    return 0;
}
