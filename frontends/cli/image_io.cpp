// image_io.cpp -- images through OpenCV, NIfTI-1 volumes through zlib.
#include "image_io.hpp"
#include "cli_util.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>

namespace gcli {

namespace {

// PNG colour type from the IHDR chunk (3 = palette), or -1 if not a PNG.
int png_color_type(const std::string &path) {
    unsigned char h[26];
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) return -1;
    size_t n = std::fread(h, 1, sizeof h, f);
    std::fclose(f);
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n < 26 || std::memcmp(h, sig, 8) != 0 || std::memcmp(h + 12, "IHDR", 4) != 0) return -1;
    return h[25];
}

void check_readable(const std::string &path) {
    std::FILE *f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error("cannot open '" + path + "': " + std::strerror(errno));
    std::fclose(f);
}

// cv::Mat (any depth, 1/3/4 channels, BGR order) -> Array (RGB order).
Array from_mat(const cv::Mat &m0, int bits) {
    cv::Mat m;
    if (m0.channels() == 4) cv::cvtColor(m0, m, cv::COLOR_BGRA2BGR);
    else if (m0.channels() == 2) {
        std::vector<cv::Mat> ch;
        cv::split(m0, ch);
        m = ch[0];
    } else
        m = m0;
    cv::Mat f;
    m.convertTo(f, CV_MAKETYPE(CV_32F, m.channels()));
    if (f.channels() == 3) cv::cvtColor(f, f, cv::COLOR_BGR2RGB);
    Array a;
    a.w = f.cols;
    a.h = f.rows;
    a.d = 1;
    a.c = f.channels();
    a.bits = bits;
    a.data.resize(a.size());
    for (int y = 0; y < f.rows; ++y)
        std::memcpy(&a.data[(size_t)y * a.w * a.c], f.ptr<float>(y), sizeof(float) * a.w * a.c);
    return a;
}

bool all_gray(const Array &a) {
    if (a.c != 3) return false;
    for (size_t i = 0; i < a.sites(); ++i) {
        const float *p = &a.data[i * 3];
        if (p[0] != p[1] || p[1] != p[2]) return false;
    }
    return true;
}

Array keep_channel0(const Array &a) {
    Array b = a;
    b.c = 1;
    b.data.resize(a.sites());
    for (size_t i = 0; i < a.sites(); ++i) b.data[i] = a.data[i * a.c];
    return b;
}

Array to_gray(const Array &a) {
    if (a.c == 1) return a;
    Array b = a;
    b.c = 1;
    b.data.resize(a.sites());
    // ITU-R BT.601 luma, as OpenCV's COLOR_RGB2GRAY.
    for (size_t i = 0; i < a.sites(); ++i) {
        const float *p = &a.data[i * a.c];
        b.data[i] = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
    }
    return b;
}

Array to_rgb(const Array &a) {
    if (a.c == 3) return a;
    Array b = a;
    b.c = 3;
    b.data.resize(a.sites() * 3);
    for (size_t i = 0; i < a.sites(); ++i)
        b.data[i * 3] = b.data[i * 3 + 1] = b.data[i * 3 + 2] = a.data[i * a.c];
    return b;
}

// Array (d == 1) -> cv::Mat of the given depth in BGR order, values round(v*scale).
cv::Mat to_mat(const Array &a, int cvdepth, double scale) {
    if (a.c != 1 && a.c != 3)
        throw Error(std::to_string(a.c) + "-channel data cannot be written as an image");
    cv::Mat f((int)a.h, (int)a.w, CV_MAKETYPE(CV_32F, a.c));
    for (int y = 0; y < f.rows; ++y)
        std::memcpy(f.ptr<float>(y), &a.data[(size_t)y * a.w * a.c], sizeof(float) * a.w * a.c);
    if (a.c == 3) cv::cvtColor(f, f, cv::COLOR_RGB2BGR);
    cv::Mat out;
    if (cvdepth == CV_32F) {
        if (scale != 1.0) f *= scale;
        return f;
    }
    // convertTo rounds to nearest and saturates; NaN would be undefined, so zero it.
    cv::patchNaNs(f, 0.0);
    f.convertTo(out, CV_MAKETYPE(cvdepth, a.c), scale);
    return out;
}

void encode_and_write(const std::string &path, const std::string &ext, const cv::Mat &m) {
    std::vector<uchar> buf;
    bool ok;
    try {
        ok = cv::imencode("." + ext, m, buf);
    } catch (const cv::Exception &e) {
        throw Error("cannot encode '" + path + "' as ." + ext + ": " + e.err);
    }
    if (!ok) throw Error("cannot encode '" + path + "' as ." + ext);
    write_file(path, std::string(buf.begin(), buf.end()));
}

} // namespace

Array read_image(const std::string &path, int want_channels) {
    check_readable(path);
    cv::Mat m;
    try {
        m = cv::imread(path, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception &e) {
        throw Error("cannot decode '" + path + "': " + e.err);
    }
    if (m.empty()) throw Error("'" + path + "' is not an image format OpenCV can read (or is corrupt)");
    int bits = m.depth() == CV_8U || m.depth() == CV_8S ? 8
             : m.depth() == CV_16U || m.depth() == CV_16S ? 16 : 32;
    Array a = from_mat(m, bits);
    if (a.c == 3 && png_color_type(path) == 3 && all_gray(a)) a = keep_channel0(a);
    if (want_channels == 1) a = to_gray(a);
    else if (want_channels == 3) a = to_rgb(a);
    return a;
}

// ---- NIfTI-1 ------------------------------------------------------------------
// Header layout (348 bytes): sizeof_hdr int@0 (=348), dim short[8]@40,
// datatype short@70, bitpix short@72, pixdim float[8]@76, vox_offset float@108,
// scl_slope float@112, scl_inter float@116, magic char[4]@344 ("n+1\0").

namespace {

const size_t NII_HDR = 348;
const long NII_MAX_SAMPLES = 1L << 31; // refuse larger volumes (8 GiB of floats)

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
    std::string raw = gz_read_all(path); // gzread also reads plain files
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
        if (total > NII_MAX_SAMPLES / n[i]) throw bad("more than 2^31 samples");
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

Array read_any(const std::string &path, int want_channels) {
    std::string ext = file_ext(path);
    if (ext == "nii" || ext == "nii.gz") {
        Array a = read_nifti(path);
        if (want_channels == 1 && a.c != 1) a = to_gray(a);
        else if (want_channels == 3 && a.c != 3) a = to_rgb(a);
        return a;
    }
    return read_image(path, want_channels);
}

void write_any(const std::string &path, const Array &a, double scale, Depth depth) {
    std::string ext = file_ext(path);
    if (ext == "nii" || ext == "nii.gz") {
        if (scale == 1.0) { write_nifti(path, a); return; }
        Array b = a;
        for (float &v : b.data) v = (float)(v * scale);
        write_nifti(path, b);
        return;
    }
    if (a.d != 1)
        throw Error("cannot write '" + path + "': a " + std::to_string(a.w) + "x" +
                    std::to_string(a.h) + "x" + std::to_string(a.d) +
                    " volume needs a .nii or .nii.gz output");
    if (ext.empty()) throw Error("cannot write '" + path + "': no file extension to choose a format");
    int cvdepth;
    if (ext == "pfm") {
        if (depth == Depth::U8 || depth == Depth::U16)
            throw Error("cannot write '" + path + "': PFM holds floats only");
        cvdepth = CV_32F;
    } else if (depth == Depth::F32) {
        throw Error("cannot write '" + path + "': ." + ext + " cannot hold floats (use .pfm)");
    } else if (depth == Depth::U16) {
        if (ext != "png" && ext != "pgm" && ext != "ppm" && ext != "tif" && ext != "tiff")
            throw Error("cannot write '" + path + "': ." + ext + " cannot hold 16-bit samples");
        cvdepth = CV_16U;
    } else if (depth == Depth::U8) {
        cvdepth = CV_8U;
    } else {
        double hi = 0;
        for (float v : a.data)
            if (std::isfinite(v)) hi = std::max(hi, std::round(v * scale));
        bool wide = hi > 255 && (ext == "png" || ext == "pgm" || ext == "ppm" ||
                                 ext == "tif" || ext == "tiff");
        cvdepth = wide ? CV_16U : CV_8U;
    }
    encode_and_write(path, ext, to_mat(a, cvdepth, scale));
}

void write_colormap(const std::string &path, const Array &a0, double lo, double hi) {
    Array a = a0;
    if (a.d > 1) { // middle slice
        Array s;
        s.w = a.w; s.h = a.h; s.c = a.c;
        size_t per = (size_t)a.w * a.h * a.c;
        s.data.assign(a.data.begin() + (a.d / 2) * per, a.data.begin() + (a.d / 2 + 1) * per);
        a = s;
    }
    if (a.c != 1) a = keep_channel0(a);
    if (!(lo < hi)) {
        bool any = false;
        for (float v : a.data)
            if (std::isfinite(v)) {
                if (!any || v < lo) lo = v;
                if (!any || v > hi) hi = v;
                any = true;
            }
        if (!(lo < hi)) hi = lo + 1;
    }
    cv::Mat g((int)a.h, (int)a.w, CV_8UC1), mask((int)a.h, (int)a.w, CV_8UC1);
    for (int y = 0; y < g.rows; ++y)
        for (int x = 0; x < g.cols; ++x) {
            float v = a.data[(size_t)y * a.w + x];
            bool ok = std::isfinite(v);
            double t = ok ? (v - lo) / (hi - lo) : 0;
            g.at<uchar>(y, x) = (uchar)std::lround(std::min(1.0, std::max(0.0, t)) * 255);
            mask.at<uchar>(y, x) = ok ? 0 : 255;
        }
    cv::Mat c;
    cv::applyColorMap(g, c, cv::COLORMAP_JET);
    c.setTo(cv::Scalar(0, 0, 0), mask);
    std::string ext = file_ext(path);
    if (ext.empty() || ext == "pfm" || ext == "nii" || ext == "nii.gz")
        throw Error("cannot write visualisation '" + path + "': use .png (or .jpg, .bmp)");
    encode_and_write(path, ext, c);
}

std::string describe_array(const Array &a) {
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    size_t nonfinite = 0;
    for (float v : a.data) {
        if (!std::isfinite(v)) { ++nonfinite; continue; }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    std::ostringstream o;
    o << "w=" << a.w << " h=" << a.h << " d=" << a.d << " c=" << a.c << " bits=" << a.bits
      << " min=" << fmt_number(lo) << " max=" << fmt_number(hi);
    if (nonfinite) o << " nonfinite=" << nonfinite;
    return o.str();
}

} // namespace gcli
