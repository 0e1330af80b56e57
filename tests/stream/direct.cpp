// direct.cpp -- the oracle of the round-trip tests when `gcut run` cannot run
// the spec: the same compute gcut-stream uses (frontends/stream/compute.hpp),
// called directly on image files, no LCM in between.
//
//   stream_direct SPEC OUT.png LEFT RIGHT [--set P=V ...]
//
// Writes round(map * scale) as a 16-bit PNG and prints "energy=<e> engine=<name>".
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "compute.hpp"

int main(int argc, char **argv)
{
    if (argc < 5) {
        std::fprintf(stderr, "usage: stream_direct SPEC OUT.png LEFT RIGHT [--set P=V ...]\n");
        return 2;
    }
    gcs::ParamList sets;
    for (int i = 5; i + 1 < argc; i += 2) {
        std::string a = argv[i + 1];
        size_t eq = a.find('=');
        if (std::string(argv[i]) != "--set" || eq == std::string::npos) return 2;
        sets.emplace_back(a.substr(0, eq), std::atof(a.c_str() + eq + 1));
    }
    std::string err;
    auto c = gcs::make_compute(argv[1], sets, err);
    if (!c) {
        std::fprintf(stderr, "stream_direct: %s\n", err.c_str());
        return 1;
    }
    std::vector<cv::Mat> imgs;
    for (int i = 3; i <= 4; i++) {
        cv::Mat m = cv::imread(argv[i], cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
        if (m.empty()) {
            std::fprintf(stderr, "stream_direct: cannot read %s\n", argv[i]);
            return 1;
        }
        if (m.channels() == 3) cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
        imgs.push_back(m);
    }
    gcs::ComputeResult r;
    if (!c->run(imgs, false, r, err)) {
        std::fprintf(stderr, "stream_direct: %s\n", err.c_str());
        return 1;
    }
    cv::Mat out(r.height, r.width, CV_16UC1);
    for (int y = 0; y < r.height; y++)
        for (int x = 0; x < r.width; x++) {
            double v = std::floor((double)(r.map[(size_t)y * r.width + x] * r.scale) + 0.5);
            out.at<uint16_t>(y, x) = (uint16_t)(v < 0 ? 0 : v > 65535 ? 65535 : v);
        }
    if (!cv::imwrite(argv[2], out)) {
        std::fprintf(stderr, "stream_direct: cannot write %s\n", argv[2]);
        return 1;
    }
    std::printf("energy=%.17g engine=%s\n", r.energy, c->engine().c_str());
    return 0;
}
