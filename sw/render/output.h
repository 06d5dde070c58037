#pragma once
// Output files are never half-written: each is written to "<path>.tmp.<pid>" in the
// same folder and renamed over `path` only when complete.  Errors throw
// std::runtime_error naming the file.
#include <cstdint>
#include <functional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace transray::render {

// 8-bit RGB, rows top first.
void write_png(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);
// The same PNG in memory (a figure embedded in an SVG, say).
std::vector<std::uint8_t> encode_png(int width, int height, const std::vector<std::uint8_t>& rgb);
// Reads what write_png wrote (tests, comparisons); throws on anything else.
std::vector<std::uint8_t> read_png(const std::string& path, int& width, int& height);

void write_json(const std::string& path, const nlohmann::json& j);

// Text for an XML (SVG) element or attribute: & < > " escaped.
std::string xml_escaped(const std::string& text);

// Another output of a render, as text (the machine's --timeline CSV and SVG).
struct TextOutput {
  std::string path, content;
};

// A render's outputs as one unit: the image and, unless `stats_path` is empty, the
// statistics, and every `extra` file are all written to their temporaries before any
// replaces its target, so a failure of one leaves none (an unwritable --stats left the
// PNG behind).
void write_image_and_stats(const std::string& png_path, int width, int height, const std::vector<std::uint8_t>& rgb,
                           const std::string& stats_path, const nlohmann::json& stats,
                           const std::vector<TextOutput>& extra = {});

namespace detail {
// How write_image_and_stats puts its staged files (temporary, target) in place: the last
// first, so the first (the image) goes last and its presence says all are there.  A
// target that exists is moved aside to "<target>.old.<pid>" before its new file takes its
// place, and if any rename fails every target is put back as it was and every temporary
// removed: either all the outputs are new or none is.  `rename` is std::filesystem::rename;
// a test passes one that fails.
using Rename = std::function<void(const std::string& from, const std::string& to, std::error_code& ec)>;
void commit_all(const std::vector<std::pair<std::string, std::string>>& staged, const Rename& rename);
}  // namespace detail

}  // namespace transray::render
