// cmd_cameras.cpp -- `gcut cameras FILE`: parse a camera set and print its geometry.
#include "cameras.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "image_io.hpp"

#include <iostream>
#include <sstream>

namespace gcli {

const char *const CAMERAS_USAGE =
    "usage: gcut cameras FILE [--project X Y Z] [--images]\n"
    "  Parses a camera set (docs/cameras.md: gcut-cameras 1 files or Middlebury\n"
    "  *_par.txt) and prints one line per view: image, P (row-major), centre, K, R, t.\n"
    "  --project X Y Z  also print the image point and depth of a world point per view\n"
    "  --images         read every view's image and print its size (all must agree)\n";

namespace {

template <class M> std::string csv(const M &m) {
    std::ostringstream o;
    bool first = true;
    for (int r = 0; r < m.rows(); ++r)
        for (int c = 0; c < m.cols(); ++c) {
            o << (first ? "" : ",") << fmt_number(m(r, c));
            first = false;
        }
    return o.str();
}

} // namespace

int cmd_cameras(const Args &a) {
    std::string file;
    bool images = false, proj = false;
    Eigen::Vector3d X(0, 0, 0);
    for (size_t i = 0; i < a.size(); ++i) {
        const std::string &s = a[i];
        if (s == "--images") images = true;
        else if (s == "--project") {
            if (i + 3 >= a.size()) throw UsageError("--project needs X Y Z");
            for (int k = 0; k < 3; ++k) X(k) = parse_double("--project", a[++i]);
            proj = true;
        } else if (s == "-h" || s == "--help") { std::cout << CAMERAS_USAGE; return 0; }
        else if (!s.empty() && s[0] == '-') throw UsageError("unknown option '" + s + "'");
        else if (file.empty()) file = s;
        else throw UsageError("unexpected argument '" + s + "'");
    }
    if (file.empty()) throw UsageError("needs a camera file\n" + std::string(CAMERAS_USAGE));
    CameraSet cs = read_cameras(file);
    long w0 = -1, h0 = -1;
    for (size_t i = 0; i < cs.views.size(); ++i) {
        const CameraView &v = cs.views[i];
        std::ostringstream line; // printed whole: a failure below leaves no half line on stdout
        line << "view=" << i << " image=" << v.image << " P=" << csv(v.P);
        if (cs.rectified) {
            line << " offset=" << fmt_number(v.ox) << "," << fmt_number(v.oy);
        } else {
            Eigen::Matrix3d K, R;
            Eigen::Vector3d t;
            if (v.has_krt) { K = v.K; R = v.R; t = v.t; }
            else if (!decompose_krt(v.P, &K, &R, &t)) throw Error(file + ": view " + std::to_string(i) + ": cannot decompose P");
            line << " centre=" << csv(camera_centre(v.P).transpose()) << " K=" << csv(K)
                      << " R=" << csv(R) << " t=" << csv(t.transpose());
        }
        if (proj) {
            double h;
            Eigen::Vector2d p = project(v.P, X, &h);
            line << " x=" << fmt_number(p(0)) << " y=" << fmt_number(p(1));
            if (!cs.rectified) line << " depth=" << fmt_number(view_depth(v, X));
        }
        if (images) {
            Array img;
            try {
                img = read_image(v.path);
            } catch (const Error &e) {
                throw Error(file + ": view " + std::to_string(i) + ": image '" + v.image +
                            "' (read as '" + v.path + "'): " + e.what());
            }
            line << " w=" << img.w << " h=" << img.h << " c=" << img.c;
            if (w0 >= 0 && (img.w != w0 || img.h != h0))
                throw Error(v.path + " is " + std::to_string(img.w) + "x" + std::to_string(img.h) +
                            " but " + cs.views[0].path + " is " + std::to_string(w0) + "x" +
                            std::to_string(h0));
            w0 = img.w;
            h0 = img.h;
        }
        std::cout << line.str() << "\n";
    }
    std::cout << "views=" << cs.views.size() << " format=" << cs.format
              << " rectified=" << (cs.rectified ? 1 : 0) << " reference=" << cs.reference << "\n";
    return 0;
}

} // namespace gcli
