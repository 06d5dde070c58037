#pragma once
// Output files are never half-written: each is written to "<path>.tmp.<pid>" in the
// same folder and renamed over `path` only when complete.  Errors throw
// std::runtime_error naming the file.
#include <cstdint>
#include <string>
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

}  // namespace transray::render
