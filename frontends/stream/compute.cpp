// compute.cpp -- see compute.hpp.
#include "compute.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <cstring>
#include <sstream>

extern "C" {
#include "gcut.h"
}

namespace gcs {
namespace {

std::string base_name(const std::string &p)
{
    size_t s = p.find_last_of('/');
    return s == std::string::npos ? p : p.substr(s + 1);
}

// Gray intensity (float) of an 8/16-bit, 1- or 3-channel image.
cv::Mat to_gray_f(const cv::Mat &m)
{
    cv::Mat f;
    m.convertTo(f, CV_32F);
    if (f.channels() == 1) return f;
    std::vector<cv::Mat> ch;
    cv::split(f, ch);
    cv::Mat g = (ch[0] + ch[1] + ch[2]) / 3.0f;
    return g;
}

// ---------------------------------------------------------------------------
// BuiltinStereo: the stand-in model, two inputs left/right.
//   D_p(d) = min(BT(p, d), trunc)            Birchfield-Tomasi on intensity
//   V(p,q) = lambda * (|I_p - I_q| < 8 ? 2 : 1) * [d_p != d_q]   (4-connected)
// optimized by alpha-expansion (gcut_mrf) in label order 0..L-1, until
// convergence.
struct Param { double value, lo, hi; bool integer; };

class BuiltinStereo : public Compute {
public:
    BuiltinStereo(const std::string &spec) : spec_(base_name(spec))
    {
        inputs_ = {"left", "right"};
        params_["disparities"] = {16, 2, 256, true};
        params_["scale"] = {16, 0, 65535, false};
        params_["lambda"] = {20, 0, 1e6, false};
        params_["trunc"] = {20, 0, 1e6, false};
        params_["cycles"] = {0, 0, 1000, true};
    }
#ifdef GCS_HAVE_MRF
    ~BuiltinStereo() override { gcut_mrf_free(mrf_); }
#endif
    const std::vector<std::string> &inputs() const override { return inputs_; }
    std::string spec_name() const override { return spec_; }
#ifdef GCS_HAVE_MRF
    std::string engine() const override { return "builtin-stereo"; }
#else
    std::string engine() const override { return "builtin-wta"; }
#endif

    bool set_params(const ParamList &changes, std::string &code, std::string &err) override
    {
        for (const auto &c : changes) {
            auto it = params_.find(c.first);
            if (it == params_.end()) {
                code = "param-unknown";
                err = "unknown parameter '" + c.first + "'";
                return false;
            }
            const Param &p = it->second;
            if (!(c.second >= p.lo && c.second <= p.hi) ||
                (p.integer && c.second != std::floor(c.second))) {
                std::ostringstream s;
                s << "parameter " << c.first << "=" << c.second << " out of range ["
                  << p.lo << ", " << p.hi << "]" << (p.integer ? " (integer)" : "");
                code = "param-range";
                err = s.str();
                return false;
            }
        }
        for (const auto &c : changes) {
            if (c.first == "disparities" && c.second != params_["disparities"].value)
                prev_.clear();
            params_[c.first].value = c.second;
        }
        return true;
    }

    bool run(const std::vector<cv::Mat> &images, bool warm, ComputeResult &out,
             std::string &err) override
    {
        if (images.size() != 2 || images[0].size() != images[1].size()) {
            err = "left and right images must have the same size";
            return false;
        }
        cv::Mat L = to_gray_f(images[0]), R = to_gray_f(images[1]);
        const int w = L.cols, h = L.rows;
        const int nl = (int)params_["disparities"].value;
        const double lambda = params_["lambda"].value, trunc = params_["trunc"].value;
        const size_t n = (size_t)w * h;
        std::vector<float> cost(n * nl);
        // BT: half-sample interpolated minima/maxima of each row.
        std::vector<float> lmin(n), lmax(n), rmin(n), rmax(n);
        auto minmax = [w, h](const cv::Mat &I, std::vector<float> &mn, std::vector<float> &mx) {
            for (int y = 0; y < h; y++) {
                const float *r = I.ptr<float>(y);
                for (int x = 0; x < w; x++) {
                    float c = r[x];
                    float a = 0.5f * (c + r[std::max(x - 1, 0)]);
                    float b = 0.5f * (c + r[std::min(x + 1, w - 1)]);
                    mn[(size_t)y * w + x] = std::min(c, std::min(a, b));
                    mx[(size_t)y * w + x] = std::max(c, std::max(a, b));
                }
            }
        };
        minmax(L, lmin, lmax);
        minmax(R, rmin, rmax);
        for (int y = 0; y < h; y++) {
            const float *lr = L.ptr<float>(y), *rr = R.ptr<float>(y);
            for (int x = 0; x < w; x++) {
                size_t p = (size_t)y * w + x;
                for (int d = 0; d < nl; d++) {
                    int xr = std::max(x - d, 0);
                    size_t q = (size_t)y * w + xr;
                    float il = lr[x], ir = rr[xr];
                    float d1 = std::max(0.0f, std::max(il - rmax[q], rmin[q] - il));
                    float d2 = std::max(0.0f, std::max(ir - lmax[p], lmin[p] - ir));
                    cost[p * nl + d] = (float)std::min<double>(std::min(d1, d2), trunc);
                }
            }
        }
        int offs[3 * 13] = {1, 0, 0, 0, 1, 0};
#ifdef GCS_HAVE_MRF
        int no = gcut_grid_offsets(4, offs);
#else
        int no = 2;
#endif
        std::vector<double> wts((size_t)no * n, 0.0);
        for (int k = 0; k < no; k++) {
            int dx = offs[3 * k], dy = offs[3 * k + 1];
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++) {
                    int x2 = x + dx, y2 = y + dy;
                    if (x2 < 0 || y2 < 0 || x2 >= w || y2 >= h) continue;
                    float diff = std::fabs(L.at<float>(y, x) - L.at<float>(y2, x2));
                    wts[(size_t)k * n + (size_t)y * w + x] = lambda * (diff < 8 ? 2.0 : 1.0);
                }
        }
#ifdef GCS_HAVE_MRF
        gcut_mrf_free(mrf_);
        mrf_ = nullptr;
        gcut_status st;
        gcut_index dims[3] = {w, h, 1};
        if ((st = gcut_mrf_create(&mrf_, (gcut_index)n, nl, nullptr)) != GCUT_OK) {
            err = std::string("gcut_mrf_create: ") + gcut_strerror(st);
            return false;
        }
        double e = 0;
        bool warmed = false;
        if ((st = gcut_mrf_set_data_costs_f(mrf_, cost.data(), cost.size())) != GCUT_OK ||
            (st = gcut_mrf_set_smooth(mrf_, GCUT_V_POTTS, 1.0, -1.0)) != GCUT_OK ||
            (st = gcut_mrf_set_grid(mrf_, dims, 4, wts.data(), wts.size())) != GCUT_OK ||
            (st = gcut_mrf_set_option(mrf_, GCUT_MRF_MAX_CYCLES, params_["cycles"].value)) !=
                GCUT_OK) {
            err = std::string("gcut_mrf: ") + gcut_mrf_errmsg(mrf_);
            return false;
        }
        if (warm && prev_.size() == n) {
            if ((st = gcut_mrf_set_labels(mrf_, prev_.data(), n)) != GCUT_OK) {
                err = std::string("gcut_mrf_set_labels: ") + gcut_mrf_errmsg(mrf_);
                return false;
            }
            warmed = true;
        }
        if ((st = gcut_mrf_optimize(mrf_, GCUT_OPT_EXPANSION, &e)) != GCUT_OK) {
            err = std::string("gcut_mrf_optimize: ") + gcut_mrf_errmsg(mrf_);
            return false;
        }
        std::vector<int> lab(n);
        gcut_mrf_get_labels(mrf_, lab.data(), n);
#else
        // libgcut has no multi-label optimizer yet: winner-take-all on the
        // data costs (placeholder until gcut_mrf lands).
        (void)wts;
        std::vector<int> lab(n);
        double e = 0;
        bool warmed = false;
        for (size_t p = 0; p < n; p++) {
            int b = 0;
            for (int d = 1; d < nl; d++)
                if (cost[p * nl + d] < cost[p * nl + b]) b = d;
            lab[p] = b;
            e += cost[p * nl + b];
        }
        (void)warm;
#endif
        prev_ = lab;
        out.width = w;
        out.height = h;
        out.map.resize(n);
        out.valid.assign(n, 1);
        for (size_t p = 0; p < n; p++) out.map[p] = (float)lab[p];
        out.quantity = "disparity";
        out.units = "pixels";
        out.scale = (float)params_["scale"].value;
        out.energy = e;
        out.warm_start = warmed;
        out.params.clear();
        for (const auto &kv : params_) out.params.emplace_back(kv.first, kv.second.value);
        return true;
    }

private:
    std::string spec_;
    std::vector<std::string> inputs_;
    std::map<std::string, Param> params_;
    std::vector<int> prev_;
#ifdef GCS_HAVE_MRF
    gcut_mrf *mrf_ = nullptr;
#endif
};


#ifdef GCS_HAVE_SPEC
// ---------------------------------------------------------------------------
// SpecCompute: any energy spec, through the DSL C API.  Images are converted as
// the gcut CLI converts them (frontends/cli/image_io.cpp): float samples as
// stored, RGB order, gray = BT.601 luma in float, gray inputs replicated for RGB
// inputs), so a frame gives what `gcut run` gives on the same files.
//
// Warm start: gcut_spec.h has no call to seed the optimizer's labeling, so with
// --warm-start the spec builds its costs (gcut_spec_build) and, when its smooth
// term is Potts, the expansion runs here on gcut_mrf from the previous labeling,
// with the spec's own data costs and edge weights.  Other smooth kinds run cold.
class SpecCompute : public Compute {
public:
    SpecCompute() = default;
    ~SpecCompute() override
    {
        gcut_spec_free(s_);
#ifdef GCS_HAVE_MRF
        gcut_mrf_free(mrf_);
#endif
    }
    bool load(const std::string &path, std::string &err)
    {
        gcut_diag dg;
        std::memset(&dg, 0, sizeof dg);
        gcut_status st = gcut_spec_parse_file(&s_, path.c_str(), nullptr, &dg);
        if (st != GCUT_OK) {
            std::ostringstream o;
            if (dg.line > 0) o << dg.source << ":" << dg.line << ":" << dg.col << ": " << dg.msg;
            else o << path << ": " << (dg.msg[0] ? dg.msg : gcut_strerror(st));
            err = o.str();
            return false;
        }
        spec_ = base_name(path);
        for (int i = 0; i < gcut_spec_input_count(s_); i++) {
            const char *name = nullptr;
            int kind = 0, bits = 0;
            gcut_spec_input_info(s_, i, &name, &kind, &bits, nullptr);
            if (kind != GCUT_SPEC_IN_GRAY && kind != GCUT_SPEC_IN_RGB) {
                err = spec_ + ": input '" + name + "' is not an image; gcut-stream feeds 2-D images only";
                return false;
            }
            inputs_.push_back(name);
            kinds_.push_back(kind);
        }
        return true;
    }
    const std::vector<std::string> &inputs() const override { return inputs_; }
    std::string spec_name() const override { return spec_; }
    std::string engine() const override { return "spec"; }

    bool set_params(const ParamList &changes, std::string &code, std::string &err) override
    {
        std::vector<std::pair<std::string, double>> old;
        for (const auto &c : changes) {
            double v = 0;
            if (gcut_spec_get_param(s_, c.first.c_str(), &v) != GCUT_OK) {
                code = "param-unknown";
                err = gcut_spec_errmsg(s_);
                restore(old);
                return false;
            }
            old.emplace_back(c.first, v);
            gcut_status st = gcut_spec_set_param(s_, c.first.c_str(), c.second);
            if (st != GCUT_OK) {
                code = st == GCUT_ERANGE ? "param-range" : "param-unknown";
                err = gcut_spec_errmsg(s_);
                restore(old);
                return false;
            }
        }
        if (gcut_spec_check(s_) != GCUT_OK) {
            code = "param-range";
            err = gcut_spec_errmsg(s_);
            restore(old);
            return false;
        }
        for (const auto &c : changes)
            if (c.first == "disparities" || c.first == "labels") prev_.clear();
        return true;
    }

    bool run(const std::vector<cv::Mat> &images, bool warm, ComputeResult &out,
             std::string &err) override
    {
        if (images.size() != inputs_.size()) {
            err = "wrong number of images";
            return false;
        }
        for (size_t i = 0; i < images.size(); i++) {
            std::vector<float> &buf = bufs_[i % 16];
            int c = kinds_[i] == GCUT_SPEC_IN_RGB ? 3 : 1;
            to_array(images[i], c, buf);
            gcut_array a;
            a.w = images[i].cols;
            a.h = images[i].rows;
            a.d = 1;
            a.c = c;
            a.data = buf.data();
            if (gcut_spec_bind(s_, inputs_[i].c_str(), &a) != GCUT_OK) {
                err = gcut_spec_errmsg(s_);
                return false;
            }
        }
        width_ = images[0].cols;
        double e = 0;
        bool warmed = false, hybrid = false;
        const double *vals = nullptr;
        int nl = 0;
        if (warm && warm_ok_ == 1 && prev_.size() == (size_t)images[0].cols * images[0].rows) {
            if (!warm_run(e, err)) return false;
            hybrid = warmed = true;   // labels_ holds the result
        } else {
            if (gcut_spec_run(s_, &e) != GCUT_OK) {
                err = gcut_spec_errmsg(s_);
                return false;
            }
        }
        gcut_array lab;
        if (gcut_spec_label_values(s_, &vals, &nl) != GCUT_OK) {
            err = gcut_spec_errmsg(s_);
            return false;
        }
        const int w = images[0].cols, h = images[0].rows;
        const size_t n = (size_t)w * h;
        out.map.resize(n);
        if (hybrid) {
            for (size_t p = 0; p < n; p++) out.map[p] = (float)vals[labels_[p]];
        } else {
            if (gcut_spec_output(s_, -1, nullptr, &lab) != GCUT_OK) {
                err = gcut_spec_errmsg(s_);
                return false;
            }
            if ((size_t)lab.w * lab.h != n) {
                err = "label map size differs from the input";
                return false;
            }
            // label indices for the next warm start
            labels_.resize(n);
            for (size_t p = 0; p < n; p++) {
                out.map[p] = lab.data[p];
                int k = 0;
                while (k < nl - 1 && (float)vals[k] != lab.data[p]) k++;
                labels_[p] = k;
            }
        }
        if (warm && warm_ok_ == 0 && !hybrid) verify_warm(e);
        prev_ = labels_;
        out.width = w;
        out.height = h;
        out.valid.assign(n, 1);
        gcut_array m;
        if (gcut_spec_output(s_, 0, "valid", &m) == GCUT_OK && (size_t)m.w * m.h == n) {
            for (size_t p = 0; p < n; p++) out.valid[p] = m.data[p] != 0;
        } else if (gcut_spec_output(s_, 0, "occlusion", &m) == GCUT_OK && (size_t)m.w * m.h == n) {
            for (size_t p = 0; p < n; p++) out.valid[p] = m.data[p] == 0;
        }
        double sc = 1;
        out.scale = gcut_spec_get_param(s_, "scale", &sc) == GCUT_OK ? (float)sc : 1.0f;
        out.quantity = "disparity";
        out.units = "pixels";
        out.energy = e;
        out.warm_start = warmed;
        out.params.clear();
        for (int i = 0; i < gcut_spec_param_count(s_); i++) {
            const char *name = nullptr;
            double v = 0;
            gcut_spec_param_info(s_, i, &name, nullptr, &v, nullptr, nullptr, nullptr, nullptr,
                                 nullptr);
            out.params.emplace_back(name, v);
        }
        return true;
    }

private:
    void restore(const std::vector<std::pair<std::string, double>> &old)
    {
        for (auto it = old.rbegin(); it != old.rend(); ++it)
            gcut_spec_set_param(s_, it->first.c_str(), it->second);
    }

    // Mat (8/16-bit, 1 or 3 channels, RGB) -> floats with c channels.
    static void to_array(const cv::Mat &m, int c, std::vector<float> &buf)
    {
        cv::Mat f;
        m.convertTo(f, CV_MAKETYPE(CV_32F, m.channels()));
        const size_t n = (size_t)m.cols * m.rows;
        buf.resize(n * c);
        for (int y = 0; y < f.rows; y++) {
            const float *r = f.ptr<float>(y);
            float *o = &buf[(size_t)y * f.cols * c];
            for (int x = 0; x < f.cols; x++) {
                if (f.channels() == c) {
                    for (int k = 0; k < c; k++) o[x * c + k] = r[x * c + k];
                } else if (c == 1) {
                    const float *p = &r[x * 3];
                    o[x] = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
                } else {
                    o[x * 3] = o[x * 3 + 1] = o[x * 3 + 2] = r[x];
                }
            }
        }
    }

    // The spec's model as a gcut_mrf (its own data costs and edge weights, Potts
    // V = [a != b]); false + notice when the spec's term is not of that form.
    bool make_mrf(std::string &why)
    {
#ifdef GCS_HAVE_MRF
        double kind = 0;
        if (gcut_spec_stat(s_, GCUT_SPEC_STAT_SMOOTH_KIND, &kind) != GCUT_OK ||
            (int)kind != GCUT_V_POTTS) {
            why = "its smooth term is not Potts";
            return false;
        }
        const float *d = nullptr;
        const double *w = nullptr;
        size_t nd = 0, nw = 0;
        int nl = 0, no = 0;
        if (gcut_spec_data_costs(s_, &d, &nd, &nl) != GCUT_OK ||
            gcut_spec_weights(s_, &w, &nw, &no) != GCUT_OK || nl <= 0 || width_ <= 0) {
            why = gcut_spec_errmsg(s_);
            return false;
        }
        const size_t n = nd / (size_t)nl;
        gcut_index dims[3] = {(gcut_index)width_, (gcut_index)(n / (size_t)width_), 1};
        int conn = no == 2 ? 4 : no == 4 ? 8 : 0;
        if (!conn) {
            why = "its neighbourhood is not 4 or 8";
            return false;
        }
        double cycles = 0;
        gcut_spec_get_param(s_, "cycles", &cycles);
        if (warm_cycles_ > 0) cycles = warm_cycles_;
        gcut_mrf_free(mrf_);
        mrf_ = nullptr;
        if (gcut_mrf_create(&mrf_, (gcut_index)n, nl, nullptr) != GCUT_OK ||
            gcut_mrf_set_data_costs_f(mrf_, d, nd) != GCUT_OK ||
            gcut_mrf_set_smooth(mrf_, GCUT_V_POTTS, 1.0, 0.0) != GCUT_OK ||
            gcut_mrf_set_grid(mrf_, dims, conn, w, nw) != GCUT_OK ||
            gcut_mrf_set_option(mrf_, GCUT_MRF_MAX_CYCLES, cycles) != GCUT_OK) {
            why = mrf_ ? gcut_mrf_errmsg(mrf_) : "out of memory";
            return false;
        }
        return true;
#else
        why = "libgcut has no gcut_mrf";
        return false;
#endif
    }

    // Once, on the first cold frame: the spec's labeling must have the same
    // energy in our gcut_mrf copy of the model as the spec reports, else warm
    // starts stay off (reported).
    void verify_warm(double e)
    {
        std::string why;
        warm_ok_ = -1;
#ifdef GCS_HAVE_MRF
        double e2 = 0;
        if (make_mrf(why)) {
            if (gcut_mrf_set_labels(mrf_, labels_.data(), labels_.size()) == GCUT_OK &&
                gcut_mrf_energy(mrf_, &e2) == GCUT_OK &&
                std::fabs(e2 - e) <= 1e-9 * std::max(1.0, std::fabs(e))) {
                warm_ok_ = 1;
                notice_ = "warm start on: the spec's energy is reproduced (E=" +
                          std::to_string(e) + ")";
                return;
            }
            why = "the copy of its energy disagrees (" + std::to_string(e2) + " vs " +
                  std::to_string(e) + ")";
        }
#else
        (void)e;
#endif
        notice_ = "warm start unavailable for " + spec_ + ": " + why +
                  "; frames run cold (gcut_spec.h has no call to seed the labeling)";
    }

    // Expansion from the previous frame's labeling on the spec's costs.
    bool warm_run(double &e, std::string &err)
    {
#ifdef GCS_HAVE_MRF
        std::string why;
        if (gcut_spec_build(s_) != GCUT_OK) {
            err = gcut_spec_errmsg(s_);
            return false;
        }
        if (!make_mrf(why)) {
            err = "warm start: " + why;
            return false;
        }
        if (gcut_mrf_set_labels(mrf_, prev_.data(), prev_.size()) != GCUT_OK ||
            gcut_mrf_optimize(mrf_, GCUT_OPT_EXPANSION, &e) != GCUT_OK) {
            err = std::string("warm start: ") + gcut_mrf_errmsg(mrf_);
            return false;
        }
        labels_.resize(prev_.size());
        gcut_mrf_get_labels(mrf_, labels_.data(), labels_.size());
        return true;
#else
        (void)e;
        err = "warm start: no gcut_mrf";
        return false;
#endif
    }

public:
    std::string take_notice() override
    {
        std::string n;
        n.swap(notice_);
        return n;
    }

    void set_warm_cycles(int n) override { warm_cycles_ = n; }

private:
    int warm_cycles_ = 0;
    int warm_ok_ = 0;   // 0 not yet checked, 1 verified, -1 unavailable
    std::string notice_;
    int width_ = 0;
    gcut_spec *s_ = nullptr;
    std::string spec_;
    std::vector<std::string> inputs_;
    std::vector<int> kinds_;
    std::vector<float> bufs_[16];
    std::vector<int> labels_, prev_;
#ifdef GCS_HAVE_MRF
    gcut_mrf *mrf_ = nullptr;
#endif
};
#endif  // GCS_HAVE_SPEC

}  // namespace

std::unique_ptr<Compute> make_compute(const std::string &spec_path, const ParamList &sets,
                                      std::string &err)
{
    std::ifstream f(spec_path);
    if (!f) {
        err = "cannot read spec '" + spec_path + "'";
        return nullptr;
    }
#ifdef GCS_HAVE_SPEC
    std::unique_ptr<SpecCompute> sc(new SpecCompute());
    if (!sc->load(spec_path, err)) return nullptr;
    std::unique_ptr<Compute> c(std::move(sc));
#else
    std::unique_ptr<Compute> c(new BuiltinStereo(spec_path));
#endif
    std::string code;
    if (!c->set_params(sets, code, err)) return nullptr;
    return c;
}

}  // namespace gcs
