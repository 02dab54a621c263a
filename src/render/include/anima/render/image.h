#pragma once
// Contact sheets (PNG files: anima/io/png.h). anima::Image is RGBA8, top row first.

#include <filesystem>
#include <span>

#include "anima/core/result.h"
#include "anima/skin/mesh.h"

namespace anima::render {

// A grid of downscaled frames, `columns` wide, row by row, with a 2-pixel dark border around and
// between the cells. cell_width 0 means frames[0].width / columns (the sheet is then about as
// wide as one frame); cells keep the frames' aspect ratio. Downscaling averages pixel areas.
// All frames must have the same size. Unused cells of the last row are border colour.
Result<Image> make_contact_sheet(std::span<const Image> frames, int columns, int cell_width = 0);

inline constexpr int kContactSheetBorder = 2;

}  // namespace anima::render
