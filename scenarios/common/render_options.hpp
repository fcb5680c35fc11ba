#pragma once
// Command-line options every scenario takes for rendering: --frames DIR, --fps, --size WxH,
// --video FILE.mp4 (CLI11), filling an engine::RenderOptions.

#include "engine/render/frame_recorder.hpp"

#include <CLI/CLI.hpp>

#include <memory>
#include <string>

namespace fbsim::scenario {

/// Parses "WIDTHxHEIGHT" (e.g. "640x480"; 'X' accepted too), each in [1, engine::kMaxImageSize].
/// @throws std::invalid_argument with the text and the expected form.
[[nodiscard]] engine::ImageSize parseImageSize(const std::string& text);

/// Registers --frames, --fps, --size and --video on `app`, writing into `options` (which
/// must outlive the parse). Values are validated while parsing (CLI11 reports bad
/// values as usage errors): fps finite and > 0, size WxH positive, --video needs --frames.
/// The camera and style are not touched: they come from the scenario's config, and
/// --size overrides only the image size (options.size).
void addRenderOptions(CLI::App& app, engine::RenderOptions& options);

/// The recorder for one run of a scenario, or null when recording is off: frames in
/// <frames_dir>/<run>, the video (if asked for) as <stem>_<run><ext>, drawn with the
/// scenario's `camera` (--size still overrides its image size).
/// @throws as engine::FrameRecorder's constructor.
[[nodiscard]] std::unique_ptr<engine::FrameRecorder> makeRunRecorder(const engine::RenderOptions& options,
                                                                     const std::string& run,
                                                                     const engine::Camera& camera);

}  // namespace fbsim::scenario
