// cmd_compare.cpp -- `gcut compare EST TRUTH`: the Middlebury-style error of an
// estimated disparity (or label) map against a ground truth.
//
//   bad = % of counted pixels with |est/est_scale - truth/truth_scale| > threshold,
// counted: mask == 255 (if a mask is given) and truth != 0 (0 = unknown truth,
// unless --keep-zero).  Last line: bad=<%> pixels=<n> mean_abs=<..> rms=<..>
#include "cli_util.hpp"
#include "commands.hpp"
#include "image_io.hpp"

#include <cmath>
#include <iostream>

namespace gcli {

const char *const COMPARE_USAGE =
    "usage: gcut compare EST TRUTH [--mask MASK] [--est-scale S] [--truth-scale T]\n"
    "                    [--threshold D] [--keep-zero]\n"
    "  Percentage of pixels where |EST/S - TRUTH/T| > D (default D = 1, S = T = 1),\n"
    "  over the pixels where MASK is 255 and TRUTH is not 0 (unknown).\n"
    "  Last line: bad=<percent> pixels=<counted> mean_abs=<mean |error|> rms=<..>\n";

int cmd_compare(const Args &a) {
    std::string est_p, truth_p, mask_p;
    double es = 1, ts = 1, thr = 1;
    bool keep_zero = false;
    for (size_t i = 0; i < a.size(); ++i) {
        const std::string &s = a[i];
        auto value = [&](const char *name) -> std::string {
            if (i + 1 >= a.size()) throw UsageError(std::string(name) + " needs a value");
            return a[++i];
        };
        if (s == "--mask") mask_p = value("--mask");
        else if (s == "--est-scale") es = parse_double("--est-scale", value("--est-scale"));
        else if (s == "--truth-scale") ts = parse_double("--truth-scale", value("--truth-scale"));
        else if (s == "--threshold") thr = parse_double("--threshold", value("--threshold"));
        else if (s == "--keep-zero") keep_zero = true;
        else if (s == "-h" || s == "--help") { std::cout << COMPARE_USAGE; return 0; }
        else if (!s.empty() && s[0] == '-') throw UsageError("unknown option '" + s + "'");
        else if (est_p.empty()) est_p = s;
        else if (truth_p.empty()) truth_p = s;
        else throw UsageError("unexpected argument '" + s + "'");
    }
    if (truth_p.empty()) throw UsageError("needs EST and TRUTH\n" + std::string(COMPARE_USAGE));
    if (es == 0 || ts == 0) throw UsageError("scales must not be 0");
    Array est = read_any(est_p, 1), truth = read_any(truth_p, 1), mask;
    auto same = [&](const Array &x, const std::string &px) {
        if (x.w != truth.w || x.h != truth.h || x.d != truth.d)
            throw Error(px + " is " + std::to_string(x.w) + "x" + std::to_string(x.h) + " but " +
                        truth_p + " is " + std::to_string(truth.w) + "x" + std::to_string(truth.h));
    };
    same(est, est_p);
    if (!mask_p.empty()) {
        mask = read_any(mask_p, 1);
        same(mask, mask_p);
    }
    size_t n = 0, bad = 0;
    double sum_abs = 0, sum_sq = 0;
    for (size_t i = 0; i < truth.data.size(); ++i) {
        if (!mask_p.empty() && mask.data[i] != 255) continue;
        double t = truth.data[i];
        if (!std::isfinite(t) || (!keep_zero && t == 0)) continue;
        double e = est.data[i] / es - t / ts;
        if (!std::isfinite(e)) e = INFINITY;
        ++n;
        if (std::fabs(e) > thr) ++bad;
        sum_abs += std::fabs(e);
        sum_sq += e * e;
    }
    if (n == 0) throw Error("no pixel to compare (mask and truth leave none)");
    std::cout << "bad=" << fmt_seconds(100.0 * bad / n) << " pixels=" << n
              << " mean_abs=" << fmt_seconds(sum_abs / n) << " rms=" << fmt_seconds(std::sqrt(sum_sq / n))
              << "\n";
    return 0;
}

} // namespace gcli
