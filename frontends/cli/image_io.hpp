// image_io.hpp -- images and volumes for the gcut CLI.
//
// Everything is read into an Array of floats: w x h x d sites, c channels,
// x fastest, then y, then z, channels interleaved (the layout of gcut_array).
// Colour images are RGB (OpenCV's BGR is swapped on the way in and out).
// Sample values are kept as stored: 8-bit 0..255, 16-bit 0..65535, PFM floats;
// nothing is normalised.
//
// Images: whatever OpenCV's imread reads (PNG 8/16-bit incl. palette PNGs, PFM,
// BMP, JPEG, PPM/PGM, TIFF, ...).  A palette PNG whose palette is gray comes back
// with one channel (the palette expanded, as PIL's convert('L') gives).
// Volumes: NIfTI-1 single files, .nii or .nii.gz (read/written with zlib).
#ifndef GCUT_CLI_IMAGE_IO_HPP
#define GCUT_CLI_IMAGE_IO_HPP

#include <string>
#include <vector>

namespace gcli {

struct Array {
    long w = 0, h = 0, d = 1;
    int c = 1;
    int bits = 32;            // source sample width: 8, 16 or 32 (float); informational
    std::vector<float> data;  // w*h*d*c samples
    std::string nifti_header; // the 348-byte header of a NIfTI source, to keep its geometry
    double spacing[3] = {1, 1, 1};

    size_t sites() const { return (size_t)w * (size_t)h * (size_t)d; }
    size_t size() const { return sites() * (size_t)c; }
    float &at(long x, long y, long z = 0, int ch = 0) {
        return data[(((size_t)z * h + y) * w + x) * c + ch];
    }
    float at(long x, long y, long z = 0, int ch = 0) const {
        return data[(((size_t)z * h + y) * w + x) * c + ch];
    }
};

// want_channels: 0 = as stored (gray palette PNGs -> 1, alpha dropped), 1 = gray
// (luma of colour input), 3 = RGB (gray replicated).  Throws Error naming the file.
Array read_image(const std::string &path, int want_channels = 0);

// NIfTI-1 (.nii or .nii.gz): uint8, int8, int16, uint16, int32, uint32, float32,
// float64; scl_slope/scl_inter applied; dims 4..7 become channels.
Array read_nifti(const std::string &path);
// The same from the (uncompressed) bytes of a file; name is used in messages.
Array parse_nifti(const std::string &bytes, const std::string &name);
// Writes float32 unless every sample is an integer in 0..255 (uint8) or
// 0..65535 (uint16).  Keeps the source header's geometry if a.nifti_header is set.
void write_nifti(const std::string &path, const Array &a);

// Any of the above by extension (.nii/.nii.gz -> volume, else image).
Array read_any(const std::string &path, int want_channels = 0);

enum class Depth { Auto, U8, U16, F32 };
// Writes an image (d == 1) by extension: .pfm float (values unchanged, scale not
// applied unless given), .png 8- or 16-bit (Auto: 16-bit if any scaled value > 255),
// others 8-bit.  Integer outputs: round(v * scale), clamped to the range.
// A volume (d > 1) must go to .nii/.nii.gz.
void write_any(const std::string &path, const Array &a, double scale = 1.0,
               Depth depth = Depth::Auto);

// A colour-mapped visualisation (.png etc.) of channel 0: [lo, hi] -> 0..255 through
// OpenCV's colormap (lo >= hi: the finite min/max).  Non-finite values are black.
// A volume shows its middle z slice.
void write_colormap(const std::string &path, const Array &a, double lo = 0, double hi = 0);

// "384x288 c=3 bits=8" style summary plus min/max.
std::string describe_array(const Array &a);

} // namespace gcli

#endif
