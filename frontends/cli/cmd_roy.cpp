// cmd_roy.cpp -- `gcut roy CAMERAS ...`: Roy-Cox n-camera stereo for any camera
// geometry (Roy, "Stereo without epipolar lines: a maximum-flow formulation",
// IJCV 1999).  The frontend builds the cost volume over the matching space Q of
// the reference view (eq. 1-3: every matching-space point is projected into every
// selected view through J W_i Q, and its cost is the variance of the intensities
// seen there); libgcut's gcut_roy_solve finds the exact minimum of eq. 5 with one
// max-flow on Roy's 3-D mesh.
#include "cameras.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "image_io.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iostream>
#include <numeric>
#include <sstream>

extern "C" {
#include "gcut.h"
}

namespace gcli {

const char *const ROY_USAGE =
    "usage: gcut roy CAMERAS -o OUT.pfm [--ref I] [--views I,J,..|--neighbours K]\n"
    "                [--depths N] [--near Z --far Z | --box X0 Y0 Z0 X1 Y1 Z1]\n"
    "                [--steps inverse|depth] [--disparities N] [--scale S]\n"
    "                [--smoothness K] [--labels OUT] [--vis OUT.png] [--ply OUT.ply]\n"
    "                [--ply-min V]\n"
    "  Roy-Cox stereo over the matching space of the reference view, any geometry.\n"
    "  Projective sets: N depths between --near and --far (or the depth range of the\n"
    "  --box corners in the reference view), uniform in inverse depth (default) or\n"
    "  in depth; OUT holds the depth of every reference pixel.  Rectified sets\n"
    "  (offsets): --disparities N labels 0..N-1, OUT holds the disparity.\n"
    "  --neighbours K uses the reference and the K views with the nearest camera\n"
    "  centres (default 4); --scale S resizes every image (and its camera) first.\n"
    "  --smoothness K (default: 0.2 x the mean gap between the smallest and the\n"
    "  N/4-th smallest cost of a pixel).  --ply writes the points of the depth map\n"
    "  (pixels brighter than --ply-min, default 10) with their colours.\n"
    "  Last line: energy=<E> seconds=<total> read_seconds= cost_seconds=\n"
    "  optimize_seconds= write_seconds= width= height= labels= views= ...\n";

namespace {

struct ViewImage {
    Array img;   // RGB or gray floats
    Mat34 P;     // for the (resized) image
    Mat34 M;     // J W_i Q
};

// Bilinear sample of all channels at (u, v); false if outside [0, w-1] x [0, h-1].
inline bool sample(const Array &a, double u, double v, float *out) {
    if (!(u >= 0.0 && v >= 0.0 && u <= (double)(a.w - 1) && v <= (double)(a.h - 1))) return false;
    long x0 = (long)u, y0 = (long)v;
    long x1 = std::min(x0 + 1, a.w - 1), y1 = std::min(y0 + 1, a.h - 1);
    float fx = (float)(u - (double)x0), fy = (float)(v - (double)y0);
    const float *p00 = &a.data[((size_t)y0 * a.w + x0) * a.c];
    const float *p01 = &a.data[((size_t)y0 * a.w + x1) * a.c];
    const float *p10 = &a.data[((size_t)y1 * a.w + x0) * a.c];
    const float *p11 = &a.data[((size_t)y1 * a.w + x1) * a.c];
    for (int c = 0; c < a.c; ++c) {
        float top = p00[c] + fx * (p01[c] - p00[c]);
        float bot = p10[c] + fx * (p11[c] - p10[c]);
        out[c] = top + fy * (bot - top);
    }
    return true;
}

Array resize_array(const Array &a, double s) {
    if (std::lround(a.w * s) < 1 || std::lround(a.h * s) < 1)
        throw UsageError("--scale " + std::to_string(s) + " makes the " + std::to_string(a.w) + "x" +
                         std::to_string(a.h) + " images empty");
    cv::Mat m((int)a.h, (int)a.w, CV_MAKETYPE(CV_32F, a.c), const_cast<float *>(a.data.data()));
    cv::Mat r;
    cv::resize(m, r, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    Array b;
    b.w = r.cols;
    b.h = r.rows;
    b.c = a.c;
    b.bits = a.bits;
    b.data.assign((float *)r.data, (float *)r.data + (size_t)r.cols * r.rows * a.c);
    return b;
}

std::vector<int> parse_index_list(const std::string &opt, const std::string &v, int n) {
    std::vector<int> out;
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back((int)parse_long(opt, item, 0, n - 1));
    if (out.empty()) throw UsageError(opt + ": empty list");
    return out;
}

void write_ply(const std::string &path, const Array &depth, const Array &ref, const CameraView &cam,
               const Mat34 &P, double min_intensity, bool rectified, size_t *n_points) {
    Eigen::Matrix4d W = Eigen::Matrix4d::Zero();
    W.topRows<3>() = P;
    W(3, 3) = 1;
    Eigen::Matrix4d Wi = W.inverse();
    (void)cam;
    std::ostringstream body;
    size_t n = 0;
    for (long y = 0; y < depth.h; ++y)
        for (long x = 0; x < depth.w; ++x) {
            float z = depth.at(x, y);
            const float *c = &ref.data[((size_t)y * ref.w + x) * ref.c];
            float lum = ref.c == 3 ? (c[0] + c[1] + c[2]) / 3 : c[0];
            if (!(z > 0) || lum < min_intensity) continue;
            // W X = (x z, y z, z, 1) for a K[R|t] camera; rectified: X = (x/s, y/s, 1/s)
            Eigen::Vector4d h = rectified ? Wi * Eigen::Vector4d(x, y, 1.0, z)
                                          : Wi * Eigen::Vector4d(x * z, y * z, z, 1.0);
            Eigen::Vector3d X = h.head<3>() / h(3);
            int r = (int)std::lround(std::min(255.f, std::max(0.f, c[0])));
            int g = (int)std::lround(std::min(255.f, std::max(0.f, ref.c == 3 ? c[1] : c[0])));
            int b = (int)std::lround(std::min(255.f, std::max(0.f, ref.c == 3 ? c[2] : c[0])));
            body << fmt_number(X(0)) << " " << fmt_number(X(1)) << " " << fmt_number(X(2)) << " "
                 << r << " " << g << " " << b << "\n";
            ++n;
        }
    std::ostringstream head;
    head << "ply\nformat ascii 1.0\ncomment gcut roy point cloud\nelement vertex " << n
         << "\nproperty float x\nproperty float y\nproperty float z\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
    write_file(path, head.str() + body.str());
    *n_points = n;
}

} // namespace

int cmd_roy(const Args &a) {
    double t_start = now_seconds();
    std::string file, out, labels_out, vis, ply, views_opt, steps = "inverse";
    int ref_opt = -1, neighbours = 4;
    long n_depths = 0;
    double znear = 0, zfar = 0, scale = 1.0, K = -1, ply_min = 10;
    bool have_box = false;
    Eigen::Vector3d box0, box1;
    for (size_t i = 0; i < a.size(); ++i) {
        const std::string &s = a[i];
        auto value = [&](const char *name) -> std::string {
            if (i + 1 >= a.size()) throw UsageError(std::string(name) + " needs a value");
            return a[++i];
        };
        if (s == "-o") out = value("-o");
        else if (s == "--labels") labels_out = value("--labels");
        else if (s == "--vis") vis = value("--vis");
        else if (s == "--ply") ply = value("--ply");
        else if (s == "--ply-min") ply_min = parse_double("--ply-min", value("--ply-min"));
        else if (s == "--ref") ref_opt = (int)parse_long("--ref", value("--ref"), 0, 1 << 20);
        else if (s == "--views") views_opt = value("--views");
        else if (s == "--neighbours") neighbours = (int)parse_long("--neighbours", value("--neighbours"), 1, 1024);
        else if (s == "--depths" || s == "--disparities") n_depths = parse_long(s, value(s.c_str()), 2, 4096);
        else if (s == "--near") znear = parse_double("--near", value("--near"));
        else if (s == "--far") zfar = parse_double("--far", value("--far"));
        else if (s == "--steps") steps = value("--steps");
        else if (s == "--scale") scale = parse_double("--scale", value("--scale"));
        else if (s == "--smoothness") {
            K = parse_double("--smoothness", value("--smoothness"));
            if (!(K >= 0)) throw UsageError("--smoothness must be >= 0 (leave it out for the default)");
        }
        else if (s == "--box") {
            if (i + 6 >= a.size()) throw UsageError("--box needs X0 Y0 Z0 X1 Y1 Z1");
            for (int k = 0; k < 3; ++k) box0(k) = parse_double("--box", a[++i]);
            for (int k = 0; k < 3; ++k) box1(k) = parse_double("--box", a[++i]);
            have_box = true;
        } else if (s == "-h" || s == "--help") { std::cout << ROY_USAGE; return 0; }
        else if (!s.empty() && s[0] == '-') throw UsageError("unknown option '" + s + "'");
        else if (file.empty()) file = s;
        else throw UsageError("unexpected argument '" + s + "'");
    }
    if (file.empty()) throw UsageError("needs a camera file\n" + std::string(ROY_USAGE));
    if (out.empty() && labels_out.empty() && vis.empty() && ply.empty()) throw UsageError("no output: give -o OUT.pfm");
    if (steps != "inverse" && steps != "depth") throw UsageError("--steps: 'inverse' or 'depth'");
    if (!(scale > 0 && scale <= 4)) throw UsageError("--scale must be in (0, 4]");
    if (n_depths == 0) n_depths = 32;

    CameraSet cs = read_cameras(file);
    int nv = (int)cs.views.size();
    int ref = ref_opt >= 0 ? ref_opt : cs.reference;
    if (ref >= nv) throw UsageError("--ref " + std::to_string(ref) + ": " + file + " has " + std::to_string(nv) + " views");
    if (nv < 2) throw Error(file + ": Roy-Cox stereo needs at least two views");

    // The views used: the reference first.
    std::vector<int> use;
    if (!views_opt.empty()) {
        use = parse_index_list("--views", views_opt, nv);
        for (size_t i = 0; i < use.size(); ++i)
            for (size_t j = 0; j < i; ++j)
                if (use[i] == use[j])
                    throw UsageError("--views: view " + std::to_string(use[i]) + " is listed twice");
        use.erase(std::remove(use.begin(), use.end(), ref), use.end());
    } else {
        std::vector<std::pair<double, int>> dist;
        Eigen::Vector3d c0 = cs.rectified ? Eigen::Vector3d(cs.views[ref].ox, cs.views[ref].oy, 0)
                                          : camera_centre(cs.views[ref].P);
        for (int i = 0; i < nv; ++i) {
            if (i == ref) continue;
            Eigen::Vector3d c = cs.rectified ? Eigen::Vector3d(cs.views[i].ox, cs.views[i].oy, 0)
                                             : camera_centre(cs.views[i].P);
            dist.push_back({(c - c0).norm(), i});
        }
        std::sort(dist.begin(), dist.end());
        // A view whose centre is the reference's (no baseline, e.g. the temple ring's
        // 11th view) sees no parallax: left out (as energies/roy-calibrated.gce does).
        double dmax = dist.empty() ? 0.0 : dist.back().first;
        dist.erase(std::remove_if(dist.begin(), dist.end(),
                                  [&](const std::pair<double, int> &d) { return !(d.first > 1e-9 * dmax); }),
                   dist.end());
        for (int k = 0; k < std::min<int>(neighbours, (int)dist.size()); ++k) use.push_back(dist[k].second);
    }
    if (use.empty()) throw UsageError("no view besides the reference");
    use.insert(use.begin(), ref);

    if (!cs.rectified && !have_box && !(znear > 0 && zfar > znear))
        throw UsageError("give 0 < --near < --far (depths in front of the reference camera) or --box");

    double t_read0 = now_seconds();
    std::vector<ViewImage> vi(use.size());
    for (size_t k = 0; k < use.size(); ++k) {
        const CameraView &v = cs.views[use[k]];
        Array img = read_image(v.path);
        if (img.c == 4 || img.c == 2) img = read_image(v.path, 3);
        Mat34 P = v.P;
        if (scale != 1.0) {
            img = resize_array(img, scale);
            if (!cs.rectified) {
                // pixel centres: x' = s (x + 0.5) - 0.5
                Eigen::Matrix3d S;
                S << scale, 0, 0.5 * scale - 0.5, 0, scale, 0.5 * scale - 0.5, 0, 0, 1;
                P = S * P;
            }
        }
        if (k > 0 && img.c != vi[0].img.c)
            throw Error(v.path + " has " + std::to_string(img.c) + " channels but " +
                        cs.views[use[0]].path + " has " + std::to_string(vi[0].img.c));
        vi[k].img = std::move(img);
        vi[k].P = P;
    }
    double read_s = now_seconds() - t_read0;
    const Array &R0 = vi[0].img;
    long W = R0.w, H = R0.h;
    int N = (int)n_depths;

    // Matching space: delta_d along the reference rays (inverse depth, or disparity
    // for a rectified set, or depth-uniform steps written as inverse depths).
    std::vector<double> delta(N), value(N); // value: depth (projective) or disparity
    CameraView refcam = cs.views[ref];
    if (!cs.rectified) {
        // Normalise the reference P (any scale and sign) so that its third row gives
        // the depth: W_ref X = (x z, y z, z, 1).
        Eigen::Matrix3d M = vi[0].P.leftCols<3>();
        double nrm = M.row(2).norm() * (M.determinant() > 0 ? 1.0 : -1.0);
        vi[0].P /= nrm;
    }
    refcam.P = vi[0].P;
    refcam.has_krt = false;
    if (cs.rectified) {
        if (scale != 1.0)
            for (ViewImage &v : vi) { (void)v; }
        for (int d = 0; d < N; ++d) {
            value[d] = d;
            delta[d] = d * scale; // offsets are per unit disparity of the original images
        }
        // With resized images a disparity s of the original is s*scale pixels here:
        // the rectified P_i = [I | (ox, oy, 0)] stays, delta carries the scale.
    } else {
        if (have_box) {
            znear = INFINITY;
            zfar = 0;
            for (int c = 0; c < 8; ++c) {
                Eigen::Vector3d X((c & 1) ? box1(0) : box0(0), (c & 2) ? box1(1) : box0(1),
                                  (c & 4) ? box1(2) : box0(2));
                double z = view_depth(refcam, X);
                znear = std::min(znear, z);
                zfar = std::max(zfar, z);
            }
            if (!(znear > 0)) throw Error("--box: the box is not entirely in front of the reference camera");
        }
        if (!(znear > 0 && zfar > znear))
            throw UsageError("give 0 < --near < --far (depths in front of the reference camera) or --box");
        for (int d = 0; d < N; ++d) {
            double t = (double)d / (N - 1);
            double z = steps == "depth" ? znear + t * (zfar - znear)
                                        : 1.0 / (1.0 / znear + t * (1.0 / zfar - 1.0 / znear));
            value[d] = z;
            delta[d] = 1.0 / z;
        }
    }
    // Q maps (a', b', d', 1) with d' replaced by delta: S = [[1,0,0,0],[0,1,0,0],[0,0,0,1],[0,0,1,0]]
    // applied to (a, b, delta, 1).  For a K[R|t] camera the third row of P has unit
    // norm over R, so W_ref X = (x z, y z, z, 1) with z the depth.
    Eigen::Matrix4d Q;
    {
        CameraView rv = refcam;
        if (cs.rectified) {
            rv.P.setZero();
            rv.P.leftCols<3>().setIdentity();
        }
        Q = matching_space_disparity(rv, 0, 1, 0, 1, 0, 1);
    }
    for (size_t k = 0; k < vi.size(); ++k) {
        CameraView v = cs.views[use[k]];
        v.P = vi[k].P;
        if (cs.rectified) {
            v.P.setZero();
            v.P.leftCols<3>().setIdentity();
            v.P(0, 3) = cs.views[use[k]].ox - cs.views[ref].ox;
            v.P(1, 3) = cs.views[use[k]].oy - cs.views[ref].oy;
        }
        vi[k].M = view_map(v, Q);
    }

    // Cost volume (Roy eq. 2-3): variance over the views that see the point
    // (projection inside the image, in front of the camera), summed over channels.
    double t_cost0 = now_seconds();
    const int C = R0.c;
    size_t n_costs = (size_t)W * H * N;
    std::vector<float> costs(n_costs);
    const float unseen = (float)(C * 128.0 * 128.0); // fewer than two views see it
    std::vector<float> buf((size_t)vi.size() * C);
    for (long y = 0; y < H; ++y)
        for (long x = 0; x < W; ++x) {
            float *cp = &costs[((size_t)y * W + x) * N];
            for (int d = 0; d < N; ++d) {
                Eigen::Vector4d m(x, y, delta[d], 1.0);
                int n = 0;
                for (size_t k = 0; k < vi.size(); ++k) {
                    if (k == 0) { // the reference sees its own pixel (no rounding at the border)
                        sample(vi[0].img, (double)x, (double)y, &buf[0]);
                        ++n;
                        continue;
                    }
                    Eigen::Vector3d p = vi[k].M * m;
                    if (!(p(2) > 0)) continue;
                    if (sample(vi[k].img, p(0) / p(2), p(1) / p(2), &buf[(size_t)n * C])) ++n;
                }
                if (n < 2) { cp[d] = unseen; continue; }
                double var = 0;
                for (int c = 0; c < C; ++c) {
                    double s = 0, s2 = 0;
                    for (int k = 0; k < n; ++k) {
                        double v = buf[(size_t)k * C + c];
                        s += v;
                        s2 += v * v;
                    }
                    double mean = s / n;
                    var += std::max(0.0, s2 / n - mean * mean);
                }
                cp[d] = (float)var;
            }
        }
    double cost_s = now_seconds() - t_cost0;

    // Default smoothness: 0.2 x mean (k-th smallest - smallest), k = N/4 (>= 3 labels).
    if (K < 0) {
        int kk = std::max(2, N / 4);
        double sum = 0;
        std::vector<float> tmp(N);
        for (size_t p = 0; p < (size_t)W * H; ++p) {
            std::copy(&costs[p * N], &costs[p * N] + N, tmp.begin());
            std::nth_element(tmp.begin(), tmp.begin() + (kk - 1), tmp.end());
            float kth = tmp[kk - 1];
            float mn = *std::min_element(tmp.begin(), tmp.begin() + kk);
            sum += kth - mn;
        }
        K = 0.2 * sum / ((double)W * H);
    }

    std::vector<int> labels((size_t)W * H);
    gcut_index dims[2] = {(gcut_index)W, (gcut_index)H};
    char err[512] = "";
    double energy = 0;
    double t_opt0 = now_seconds();
    gcut_status st = gcut_roy_solve(dims, N, costs.data(), n_costs, K, nullptr, 0, labels.data(),
                                    labels.size(), &energy, err, sizeof err);
    double opt_s = now_seconds() - t_opt0;
    if (st != GCUT_OK) throw Error(std::string("Roy-Cox solve failed: ") + (err[0] ? err : gcut_strerror(st)));
    std::vector<float>().swap(costs);

    double t_w0 = now_seconds();
    Array dep;
    dep.w = W;
    dep.h = H;
    dep.data.resize((size_t)W * H);
    Array lab = dep;
    for (size_t p = 0; p < labels.size(); ++p) {
        dep.data[p] = (float)value[labels[p]];
        lab.data[p] = (float)labels[p];
    }
    if (!out.empty()) write_any(out, dep, 1.0, file_ext(out) == "pfm" ? Depth::F32 : Depth::Auto);
    if (!labels_out.empty()) write_any(labels_out, lab);
    if (!vis.empty()) write_colormap(vis, lab, 0, N - 1);
    size_t n_points = 0;
    if (!ply.empty()) {
        Array dd = dep;
        if (cs.rectified)
            for (size_t p = 0; p < labels.size(); ++p) dd.data[p] = (float)(labels[p] * scale);
        Mat34 Pref = refcam.P;
        if (cs.rectified) { Pref.setZero(); Pref.leftCols<3>().setIdentity(); }
        if (cs.rectified)
            for (size_t p = 0; p < labels.size(); ++p) if (dd.data[p] <= 0) dd.data[p] = -1;
        write_ply(ply, dd, R0, refcam, Pref, ply_min, cs.rectified, &n_points);
    }
    double write_s = now_seconds() - t_w0;

    std::cout << "energy=" << fmt_number(energy) << " seconds=" << fmt_seconds(now_seconds() - t_start)
              << " read_seconds=" << fmt_seconds(read_s) << " cost_seconds=" << fmt_seconds(cost_s)
              << " optimize_seconds=" << fmt_seconds(opt_s) << " write_seconds=" << fmt_seconds(write_s)
              << " width=" << W << " height=" << H << " labels=" << N << " views=" << vi.size()
              << " smoothness=" << fmt_number(K);
    if (!cs.rectified) std::cout << " near=" << fmt_number(value[0]) << " far=" << fmt_number(value[N - 1]);
    if (!ply.empty()) std::cout << " points=" << n_points;
    std::cout << "\n";
    return 0;
}

} // namespace gcli
