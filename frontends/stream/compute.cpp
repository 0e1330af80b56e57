// compute.cpp -- see compute.hpp.
#include "compute.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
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
// Warm start: with --warm-start, frame k's run starts from frame k-1's labeling
// (gcut_spec_set_labels / gcut_spec_get_labels); --warm-cycles and --warm-moves
// bound the warm runs (GCUT_SPEC_RUN_WARM_CYCLES, GCUT_SPEC_RUN_MAX_MOVES; with a
// move budget the label order seed changes from frame to frame, so that
// successive frames expand different labels).
class SpecCompute : public Compute {
public:
    SpecCompute() = default;
    ~SpecCompute() override { gcut_spec_free(s_); }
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
        bufs_.resize(inputs_.size());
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
        // a changed label set makes the previous labels meaningless (set_labels
        // would reject them anyway)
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
        double t0 = now_s();
        // each frame's images are bound together: without this, a frame of another
        // size than the last one failed against the last frame's other image
        if (gcut_spec_unbind(s_, nullptr) != GCUT_OK) {
            err = gcut_spec_errmsg(s_);
            return false;
        }
        for (size_t i = 0; i < images.size(); i++) {
            std::vector<float> &buf = bufs_[i];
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
        const int w = images[0].cols, h = images[0].rows;
        const size_t n = (size_t)w * h;
        double t1 = now_s();
        // build first (timed on its own; set_labels then checks against the
        // built sizes and label count at once)
        if (gcut_spec_build(s_) != GCUT_OK) {
            err = gcut_spec_errmsg(s_);
            return false;
        }
        double t1b = now_s();
        double e = 0;
        bool warmed = false;
        if (warm && warm_ok_ && prev_.size() == n) {
            gcut_status st = gcut_spec_set_labels(s_, prev_.data(), n);
            if (st == GCUT_OK) warmed = true;
            else if (st == GCUT_EUNSUPPORTED) {
                warm_ok_ = false;
                notice_ = "warm start unavailable for " + spec_ + ": " + gcut_spec_errmsg(s_) +
                          "; frames run cold";
            } else
                notice_ = std::string("previous labels do not fit this frame, it runs cold: ") +
                          gcut_spec_errmsg(s_);
        }
        if (warm && warm_ok_ && !noticed_) {
            noticed_ = true;
            notice_ = "warm start on (gcut_spec_set_labels)" +
                      (warm_cycles_ > 0 ? ", " + std::to_string(warm_cycles_) + " cycle(s)" : std::string()) +
                      (warm_moves_ > 0 ? ", " + std::to_string(warm_moves_) + " move(s) per frame" : std::string()) +
                      (warm_tol_ > 0 ? ", stop when " + std::to_string(warm_window_) + " moves gain < " +
                                           std::to_string(warm_tol_) + " E" : std::string());
        }
        frame_no_++;
        gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_WARM_CYCLES, warm_cycles_ > 0 ? warm_cycles_ : -1);
        gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_MAX_MOVES, warmed ? warm_moves_ : 0);
        gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_TOLERANCE, warmed ? warm_tol_ : 0);
        gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_WINDOW, warm_window_);
        gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_SEED,
                                 warmed && (warm_moves_ > 0 || warm_tol_ > 0)
                                     ? (double)(frame_no_ % 2147483647) : -1.0);
        gcut_status st = gcut_spec_run(s_, &e);
        if (st != GCUT_OK && warmed) {
            // e.g. the label set changed with the inputs: the frame runs cold
            // rather than being lost (the failed run cleared the start labeling)
            notice_ = std::string("warm start failed, frame run cold: ") + gcut_spec_errmsg(s_);
            warmed = false;
            gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_MAX_MOVES, 0);
            gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_TOLERANCE, 0);
            gcut_spec_set_run_option(s_, GCUT_SPEC_RUN_SEED, -1);
            st = gcut_spec_run(s_, &e);
        }
        if (st != GCUT_OK) {
            err = gcut_spec_errmsg(s_);
            return false;
        }
        double t2 = now_s();
        gcut_array lab;
        if (gcut_spec_output(s_, -1, nullptr, &lab) != GCUT_OK || (size_t)lab.w * lab.h != n) {
            err = "label map missing or of another size than the input";
            return false;
        }
        out.map.assign(lab.data, lab.data + n);
        prev_.resize(n);
        if (gcut_spec_get_labels(s_, prev_.data(), n) != GCUT_OK) prev_.clear();
        out.width = w;
        out.height = h;
        out.valid.assign(n, 1);
        gcut_array m;
        if (gcut_spec_output(s_, 0, "valid", &m) == GCUT_OK && (size_t)m.w * m.h == n) {
            for (size_t p = 0; p < n; p++) out.valid[p] = m.data[p] != 0;
        } else if (gcut_spec_output(s_, 0, "occlusion", &m) == GCUT_OK && (size_t)m.w * m.h == n) {
            for (size_t p = 0; p < n; p++) out.valid[p] = m.data[p] == 0;
        }
        out.params.clear();
        for (int i = 0; i < gcut_spec_param_count(s_); i++) {
            const char *name = nullptr;
            double v = 0;
            gcut_spec_param_info(s_, i, &name, nullptr, &v, nullptr, nullptr, nullptr, nullptr,
                                 nullptr);
            out.params.emplace_back(name, v);
        }
        double sc = 1;
        if (gcut_spec_get_param(s_, "scale", &sc) == GCUT_OK) {
            // the stereo specs: the label map in pixels of disparity, gcut run writes
            // it times their 'scale' parameter
            out.scale = (float)sc;
            out.quantity = "disparity";
            out.units = "pixels";
        } else {
            // any other spec: its first output, exactly what gcut run writes
            const char *oname = nullptr;
            gcut_array o;
            if (gcut_spec_output_count(s_) > 0 &&
                gcut_spec_output_info(s_, 0, &oname, nullptr) == GCUT_OK &&
                gcut_spec_output(s_, 0, nullptr, &o) == GCUT_OK && (size_t)o.w * o.h == n) {
                out.map.assign(o.data, o.data + n);
                out.quantity = oname;
            } else
                out.quantity = "label";
            out.units = "";
            out.scale = 1.0f;
        }
        out.energy = e;
        out.warm_start = warmed;
        double v = 0;
        // thread CPU: the build; the run, split by the spec's own optimizer
        // time (process CPU, clock(): the LCM thread's share is small)
        out.t_convert = t1 - t0;
        out.t_costs = t1b - t1;
        double opt = gcut_spec_stat(s_, GCUT_SPEC_STAT_OPTIMIZE_SECONDS, &v) == GCUT_OK ? v : 0;
        out.t_optimize = std::min(opt, t2 - t1b);
        out.t_run_other = (t2 - t1b) - out.t_optimize;
        out.moves = gcut_spec_stat(s_, GCUT_SPEC_STAT_MOVES, &v) == GCUT_OK ? (int)v : 0;
        out.start_energy = gcut_spec_stat(s_, GCUT_SPEC_STAT_START_ENERGY, &v) == GCUT_OK ? v : std::nan("");
        out.t_outputs = now_s() - t2;
        return true;
    }

private:
    // CPU time of the calling thread: the stages are timed in CPU seconds, so
    // that other processes on the core do not inflate them
    static double now_s()
    {
        struct timespec ts;
        if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) != 0) return 0.0;
        return ts.tv_sec + ts.tv_nsec * 1e-9;
    }

    void restore(const std::vector<std::pair<std::string, double>> &old)
    {
        for (auto it = old.rbegin(); it != old.rend(); ++it)
            gcut_spec_set_param(s_, it->first.c_str(), it->second);
    }

    // Mat (8/16-bit, 1 or 3 channels, RGB) -> floats with c channels.
    static void to_array(const cv::Mat &m, int c, std::vector<float> &buf)
    {
        const size_t n = (size_t)m.cols * m.rows;
        buf.resize(n * c);
        if (m.channels() == c) {
            // same layout: one conversion straight into the buffer
            cv::Mat dst(m.rows, m.cols, CV_MAKETYPE(CV_32F, c), buf.data());
            m.convertTo(dst, CV_MAKETYPE(CV_32F, c));
            return;
        }
        cv::Mat f;
        m.convertTo(f, CV_MAKETYPE(CV_32F, m.channels()));
        for (int y = 0; y < f.rows; y++) {
            const float *r = f.ptr<float>(y);
            float *o = &buf[(size_t)y * f.cols * c];
            for (int x = 0; x < f.cols; x++) {
                if (c == 1) {
                    const float *p = &r[x * 3];
                    o[x] = 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
                } else {
                    o[x * 3] = o[x * 3 + 1] = o[x * 3 + 2] = r[x];
                }
            }
        }
    }

public:
    std::string take_notice() override
    {
        std::string n;
        n.swap(notice_);
        return n;
    }

    void set_warm_cycles(int n) override { warm_cycles_ = n; }
    void set_warm_moves(int n) override { warm_moves_ = n; }
    void set_warm_tolerance(double tol, int window) override
    {
        warm_tol_ = tol;
        warm_window_ = window;
    }

private:
    int warm_cycles_ = 0, warm_moves_ = 0, warm_window_ = 0;
    double warm_tol_ = 0;
    bool warm_ok_ = true, noticed_ = false;
    long frame_no_ = 0;
    std::string notice_;
    gcut_spec *s_ = nullptr;
    std::string spec_;
    std::vector<std::string> inputs_;
    std::vector<int> kinds_;
    std::vector<std::vector<float>> bufs_;
    std::vector<int> prev_;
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
