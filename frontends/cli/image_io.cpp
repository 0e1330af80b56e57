// image_io.cpp -- images through OpenCV, NIfTI-1 volumes through zlib.
#include "image_io.hpp"
#include "cli_util.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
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

// Channel counts a gray or rgb input accepts: 1 gray, 2 gray + alpha, 3 RGB,
// 4 RGBA (alpha ignored); anything else (e.g. a 5-component NIfTI) is refused.
static void check_channels(const Array &a) {
    if (a.c < 1 || a.c > 4)
        throw Error(std::to_string(a.c) + "-channel data: an image input takes 1 (gray), 2 (gray + "
                    "alpha), 3 (RGB) or 4 (RGBA) channels");
}

Array to_gray(const Array &a) {
    if (a.c == 1) return a;
    check_channels(a);
    if (a.c == 2) return keep_channel0(a);   // gray + alpha
    Array b = a;
    b.c = 1;
    b.data.resize(a.sites());
    // ITU-R BT.601 luma, as OpenCV's COLOR_RGB2GRAY; integer sources (8/16-bit)
    // give integers as OpenCV does (so 255 stays 255: seeds keep their codes).
    bool integral = a.bits <= 16;
    for (size_t i = 0; i < a.sites(); ++i) {
        const float *p = &a.data[i * a.c];
        double y = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
        b.data[i] = (float)(integral ? std::round(y) : y);
    }
    return b;
}

Array to_rgb(const Array &a) {
    if (a.c == 3) return a;
    check_channels(a);
    Array b = a;
    b.c = 3;
    b.data.resize(a.sites() * 3);
    for (size_t i = 0; i < a.sites(); ++i) {
        const float *p = &a.data[i * a.c];
        if (a.c == 4) {                 // RGBA: drop alpha
            b.data[i * 3] = p[0]; b.data[i * 3 + 1] = p[1]; b.data[i * 3 + 2] = p[2];
        } else                          // gray (+ alpha): replicated
            b.data[i * 3] = b.data[i * 3 + 1] = b.data[i * 3 + 2] = p[0];
    }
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
    // OpenCV's imread prints a decoder's failure on std::cerr itself ("imread_(...):
    // can't read data: ..."): caught here, so the error is the one line of ours,
    // with OpenCV's reason in it
    std::ostringstream said;
    std::streambuf *cerr_buf = std::cerr.rdbuf(said.rdbuf());
    try {
        m = cv::imread(path, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception &e) {
        std::cerr.rdbuf(cerr_buf);
        throw Error("cannot decode '" + path + "': " + e.err);
    }
    std::cerr.rdbuf(cerr_buf);
    if (m.empty()) {
        std::string why = said.str();
        size_t k = why.find("error: ");
        if (k != std::string::npos) why = why.substr(k + 7);
        while (!why.empty() && (why.back() == '\n' || why.back() == ' ')) why.pop_back();
        size_t nl;
        while ((nl = why.find('\n')) != std::string::npos) why[nl] = ' ';
        throw Error("'" + path + "' is not an image format OpenCV can read (or is corrupt)" +
                    (why.empty() ? std::string() : ": " + why));
    }
    if (!said.str().empty()) std::cerr << said.str();   // a warning about an image it did read
    int bits = m.depth() == CV_8U || m.depth() == CV_8S ? 8
             : m.depth() == CV_16U || m.depth() == CV_16S ? 16 : 32;
    Array a = from_mat(m, bits);
    if (a.c == 3 && png_color_type(path) == 3 && all_gray(a)) a = keep_channel0(a);
    if (want_channels == 1) a = to_gray(a);
    else if (want_channels == 3) a = to_rgb(a);
    return a;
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
