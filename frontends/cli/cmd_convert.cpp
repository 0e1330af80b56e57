// cmd_convert.cpp -- `gcut convert IN OUT` and `gcut info FILE`: the image and
// volume I/O layer on its own (format conversion, colour maps, summaries).
#include "cli_util.hpp"
#include "commands.hpp"
#include "image_io.hpp"

#include <iostream>

namespace gcli {

const char *const CONVERT_USAGE =
    "usage: gcut convert IN OUT [--gray|--rgb] [--scale S] [--depth 8|16|float]\n"
    "                           [--colormap [--range LO HI]]\n"
    "       gcut info FILE [--gray|--rgb] [--values]\n"
    "  Reads any image OpenCV reads (palette PNGs expanded, 16-bit kept, PFM) or a\n"
    "  NIfTI-1 volume (.nii, .nii.gz); writes by OUT's extension: .png (8/16-bit),\n"
    "  .pfm (float), .nii/.nii.gz, other OpenCV formats (8-bit).  --colormap writes a\n"
    "  colour-mapped picture of channel 0 instead.  --values (info) prints every\n"
    "  sample, x fastest, channels interleaved.\n";

int cmd_convert(const Args &a) {
    std::string in, out;
    int want = 0;
    double scale = 1.0, lo = 0, hi = 0;
    Depth depth = Depth::Auto;
    bool cmap = false;
    for (size_t i = 0; i < a.size(); ++i) {
        const std::string &s = a[i];
        auto value = [&](const char *name) -> std::string {
            if (i + 1 >= a.size()) throw UsageError(std::string(name) + " needs a value");
            return a[++i];
        };
        if (s == "--gray") want = 1;
        else if (s == "--rgb") want = 3;
        else if (s == "--scale") scale = parse_double("--scale", value("--scale"));
        else if (s == "--colormap") cmap = true;
        else if (s == "--range") {
            lo = parse_double("--range", value("--range"));
            hi = parse_double("--range", value("--range"));
        } else if (s == "--depth") {
            std::string d = value("--depth");
            if (d == "8") depth = Depth::U8;
            else if (d == "16") depth = Depth::U16;
            else if (d == "float" || d == "32") depth = Depth::F32;
            else throw UsageError("--depth: '" + d + "' is not 8, 16 or float");
        } else if (s == "-h" || s == "--help") { std::cout << CONVERT_USAGE; return 0; }
        else if (!s.empty() && s[0] == '-') throw UsageError("unknown option '" + s + "'");
        else if (in.empty()) in = s;
        else if (out.empty()) out = s;
        else throw UsageError("unexpected argument '" + s + "'");
    }
    if (out.empty()) throw UsageError("needs an input and an output file\n" + std::string(CONVERT_USAGE));
    Array img = read_any(in, want);
    if (cmap) write_colormap(out, img, lo, hi);
    else write_any(out, img, scale, depth);
    return 0;
}

int cmd_info(const Args &a) {
    std::string in;
    int want = 0;
    bool values = false;
    for (const std::string &s : a) {
        if (s == "--gray") want = 1;
        else if (s == "--rgb") want = 3;
        else if (s == "--values") values = true;
        else if (s == "-h" || s == "--help") { std::cout << CONVERT_USAGE; return 0; }
        else if (!s.empty() && s[0] == '-') throw UsageError("unknown option '" + s + "'");
        else if (in.empty()) in = s;
        else throw UsageError("unexpected argument '" + s + "'");
    }
    if (in.empty()) throw UsageError("needs a file\n" + std::string(CONVERT_USAGE));
    Array img = read_any(in, want);
    if (values) {
        std::string line;
        for (size_t i = 0; i < img.data.size(); ++i) {
            line += fmt_number(img.data[i]);
            line += (i + 1) % ((size_t)img.w * img.c) == 0 ? '\n' : ' ';
            if (line.size() > 1 << 16) { std::cout << line; line.clear(); }
        }
        std::cout << line;
    }
    std::cout << describe_array(img) << "\n";
    return 0;
}

} // namespace gcli
