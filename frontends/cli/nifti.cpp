// nifti.cpp -- NIfTI-1 volumes (.nii, .nii.gz through zlib) for the gcut CLI.
// OpenCV does not read NIfTI; this is the one format written by hand here.
#include "cli_util.hpp"
#include "image_io.hpp"

#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace gcli {

// ---- NIfTI-1 ------------------------------------------------------------------
// Header layout (348 bytes): sizeof_hdr int@0 (=348), dim short[8]@40,
// datatype short@70, bitpix short@72, pixdim float[8]@76, vox_offset float@108,
// scl_slope float@112, scl_inter float@116, magic char[4]@344 ("n+1\0").

namespace {

const size_t NII_HDR = 348;
const long NII_MAX_SAMPLES = 0x7fffffffL; // refuse larger volumes (8 GiB of floats)

enum {
    DT_UINT8 = 2, DT_INT16 = 4, DT_INT32 = 8, DT_FLOAT32 = 16, DT_FLOAT64 = 64,
    DT_INT8 = 256, DT_UINT16 = 512, DT_UINT32 = 768
};

template <class T> T get(const unsigned char *p, bool swap) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (swap) std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}
template <class T> void put(unsigned char *p, T v) { std::memcpy(p, &v, sizeof(T)); }

void check_readable(const std::string &path) {
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error("cannot open '" + path + "': " + std::strerror(errno));
    std::fclose(f);
}

std::string gz_read_all(const std::string &path) {
    check_readable(path);
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f) throw Error("cannot open '" + path + "'");
    std::string out;
    char buf[1 << 16];
    int n;
    while ((n = gzread(f, buf, sizeof buf)) > 0) {
        out.append(buf, (size_t)n);
        if (out.size() > (size_t)NII_MAX_SAMPLES * 8 + 4096) {
            gzclose(f);
            throw Error("'" + path + "' is too large");
        }
    }
    int err = 0;
    const char *msg = gzerror(f, &err);
    std::string m = msg ? msg : "";
    gzclose(f);
    if (n < 0 || (err != Z_OK && err != Z_STREAM_END))
        throw Error("cannot read '" + path + "': " + (m.empty() ? "gzip error" : m));
    return out;
}

} // namespace

Array read_nifti(const std::string &path) {
    return parse_nifti(gz_read_all(path), path); // gzread also reads plain files
}

Array parse_nifti(const std::string &raw, const std::string &path) {
    const unsigned char *h = reinterpret_cast<const unsigned char *>(raw.data());
    auto bad = [&](const std::string &m) { return Error(path + ": not a NIfTI-1 volume: " + m); };
    if (raw.size() < NII_HDR) throw bad("file shorter than the 348-byte header");
    bool swap;
    if (get<int32_t>(h, false) == 348) swap = false;
    else if (get<int32_t>(h, true) == 348) swap = true;
    else throw bad("sizeof_hdr is not 348");
    if (std::memcmp(h + 344, "n+1", 4) != 0) {
        if (std::memcmp(h + 344, "ni1", 4) == 0)
            throw bad("a .hdr/.img pair (magic ni1); only single .nii files are read");
        throw bad("magic is not \"n+1\"");
    }
    int16_t dim[8];
    for (int i = 0; i < 8; ++i) dim[i] = get<int16_t>(h + 40 + 2 * i, swap);
    if (dim[0] < 1 || dim[0] > 7) throw bad("dim[0] = " + std::to_string(dim[0]) + " not in 1..7");
    long n[8] = {1, 1, 1, 1, 1, 1, 1, 1};
    long total = 1;
    for (int i = 1; i <= dim[0]; ++i) {
        if (dim[i] < 1) throw bad("dim[" + std::to_string(i) + "] = " + std::to_string(dim[i]));
        n[i] = dim[i];
        if (total > NII_MAX_SAMPLES / n[i]) throw bad("2^31 samples or more");
        total *= n[i];
    }
    int dt = get<int16_t>(h + 70, swap);
    int bytes;
    switch (dt) {
    case DT_UINT8: case DT_INT8: bytes = 1; break;
    case DT_INT16: case DT_UINT16: bytes = 2; break;
    case DT_INT32: case DT_UINT32: case DT_FLOAT32: bytes = 4; break;
    case DT_FLOAT64: bytes = 8; break;
    default: throw bad("datatype " + std::to_string(dt) + " is not supported "
                       "(uint8, int8, int16, uint16, int32, uint32, float32, float64)");
    }
    float off_f = get<float>(h + 108, swap);
    if (!(off_f >= (float)NII_HDR) || off_f > (float)raw.size())
        throw bad("vox_offset " + std::to_string(off_f) + " outside the file");
    size_t off = (size_t)off_f;
    if ((raw.size() - off) / (size_t)bytes < (size_t)total)
        throw Error(path + ": truncated: " + std::to_string(total) + " samples of " +
                    std::to_string(bytes) + " bytes expected after offset " + std::to_string(off));
    float slope = get<float>(h + 112, swap), inter = get<float>(h + 116, swap);
    bool scaled = std::isfinite(slope) && slope != 0.0f && !(slope == 1.0f && inter == 0.0f);
    if (scaled && !std::isfinite(inter)) inter = 0.0f;

    Array a;
    a.w = n[1];
    a.h = n[2];
    a.d = n[3];
    a.c = (int)(n[4] * n[5] * n[6] * n[7]);
    a.bits = bytes >= 4 ? 32 : bytes * 8;
    for (int i = 0; i < 3; ++i) {
        float s = get<float>(h + 76 + 4 * (i + 1), swap);
        a.spacing[i] = std::isfinite(s) && s > 0 ? s : 1.0;
    }
    a.data.resize((size_t)total);
    const unsigned char *p = h + off;
    size_t sites = a.sites();
    for (long k = 0; k < total; ++k, p += bytes) {
        double v;
        switch (dt) {
        case DT_UINT8: v = *p; break;
        case DT_INT8: v = (signed char)*p; break;
        case DT_INT16: v = get<int16_t>(p, swap); break;
        case DT_UINT16: v = get<uint16_t>(p, swap); break;
        case DT_INT32: v = get<int32_t>(p, swap); break;
        case DT_UINT32: v = get<uint32_t>(p, swap); break;
        case DT_FLOAT32: v = get<float>(p, swap); break;
        default: v = get<double>(p, swap); break;
        }
        if (scaled) v = v * slope + inter;
        // File order: x fastest, then y, z, then the 4th..7th dims (one volume each);
        // stored channel-interleaved.
        size_t site = (size_t)k % sites, ch = (size_t)k / sites;
        a.data[site * a.c + ch] = (float)v;
    }
    a.nifti_header.assign(raw.data(), NII_HDR);
    if (swap) a.nifti_header.clear(); // do not reuse a foreign-endian header
    return a;
}

void write_nifti(const std::string &path, const Array &a) {
    if (a.w > 32767 || a.h > 32767 || a.d > 32767 || a.c > 32767)
        throw Error("cannot write '" + path + "': NIfTI-1 dimensions are limited to 32767");
    bool integral = true;
    float lo = 0, hi = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        float v = a.data[i];
        if (!(v == std::floor(v))) { integral = false; break; }
        if (i == 0 || v < lo) lo = v;
        if (i == 0 || v > hi) hi = v;
    }
    int dt = DT_FLOAT32, bytes = 4;
    if (integral && lo >= 0 && hi <= 255) dt = DT_UINT8, bytes = 1;
    else if (integral && lo >= 0 && hi <= 65535) dt = DT_UINT16, bytes = 2;

    unsigned char h[352];
    std::memset(h, 0, sizeof h);
    if (a.nifti_header.size() == NII_HDR) std::memcpy(h, a.nifti_header.data(), NII_HDR);
    put<int32_t>(h, 348);
    int16_t dim[8] = {(int16_t)(a.c > 1 ? 5 : 3), (int16_t)a.w, (int16_t)a.h, (int16_t)a.d,
                      1, (int16_t)a.c, 1, 1};
    for (int i = 0; i < 8; ++i) put<int16_t>(h + 40 + 2 * i, dim[i]);
    put<int16_t>(h + 70, (int16_t)dt);
    put<int16_t>(h + 72, (int16_t)(bytes * 8));
    if (a.nifti_header.size() != NII_HDR) {
        float pix[8] = {1, (float)a.spacing[0], (float)a.spacing[1], (float)a.spacing[2], 1, 1, 1, 1};
        for (int i = 0; i < 8; ++i) put<float>(h + 76 + 4 * i, pix[i]);
        put<char>(h + 123, 10); // xyzt_units: mm, s
    }
    put<float>(h + 108, 352.0f);
    put<float>(h + 112, 1.0f); // scl_slope
    put<float>(h + 116, 0.0f); // scl_inter
    put<float>(h + 124, hi);   // cal_max
    put<float>(h + 128, lo);   // cal_min
    std::memcpy(h + 344, "n+1", 4);
    // bytes 348..351: extension flag = 0.

    std::string out(reinterpret_cast<char *>(h), sizeof h);
    out.reserve(sizeof h + a.data.size() * (size_t)bytes);
    size_t sites = a.sites();
    for (int ch = 0; ch < a.c; ++ch)
        for (size_t s = 0; s < sites; ++s) {
            float v = a.data[s * a.c + ch];
            unsigned char b[4];
            if (dt == DT_UINT8) b[0] = (unsigned char)v;
            else if (dt == DT_UINT16) { uint16_t u = (uint16_t)v; std::memcpy(b, &u, 2); }
            else std::memcpy(b, &v, 4);
            out.append(reinterpret_cast<char *>(b), (size_t)bytes);
        }
    if (file_ext(path) == "nii.gz") {
        gzFile f = gzopen(path.c_str(), "wb6");
        if (!f) throw Error("cannot write '" + path + "': " + std::strerror(errno ? errno : EIO));
        size_t done = 0;
        bool ok = true;
        while (done < out.size() && ok) {
            unsigned chunk = (unsigned)std::min<size_t>(out.size() - done, 1u << 30);
            ok = gzwrite(f, out.data() + done, chunk) == (int)chunk;
            done += chunk;
        }
        if (gzclose(f) != Z_OK || !ok) throw Error("cannot write '" + path + "'");
    } else {
        write_file(path, out);
    }
}

} // namespace gcli
