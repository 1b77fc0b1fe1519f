#pragma once
// Reading .oni recordings (OpenNI's file format, written by openni::Recorder; MOTL writes them
// with sim::OniWriter) frame by frame: every depth frame, once, in recording order, none skipped.
//
// OpenNI's player runs on its own thread; at its default speed it pushes frames at recorded pace
// whether or not they are read, and at speed 0 as fast as it can (both lose frames a slow reader
// does not take). The reader therefore plays in manual mode (speed −1): the player delivers a
// frame when one is waited for, and waiting is bounded (OpenNI::waitForAnyStream with a
// timeout, not readFrame, which can wait forever), and the number of frames is the file's own
// count, so the end is known without waiting for a frame that will not come.
//
// Timestamps: OpenNI's recorder rebases them, so the first frame of a recording is at 0 and the
// others keep their recorded intervals. DepthImage::stamp_ns is that time (ns since the first
// frame), on no host timeline; sequence is the frame's position (0, 1, ...).
//
// Thread-compatible (one thread uses a reader; OpenNI is called on it, so it should live as long
// as the process uses OpenNI: see xtion_client.hpp). Holds an OpenNiSession for its lifetime.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "motl/core/depth_image.hpp"

namespace motl::xtion {

class OniReader {
 public:
  // Throws std::runtime_error when `path` is not a readable recording with a DEPTH_1_MM stream.
  explicit OniReader(const std::string& path, std::chrono::milliseconds frame_timeout = std::chrono::seconds(5));
  ~OniReader();
  OniReader(const OniReader&) = delete;
  OniReader& operator=(const OniReader&) = delete;

  std::size_t frame_count() const;
  int width() const;
  int height() const;
  int fps() const;
  CameraIntrinsics intrinsics() const;  // from the recorded fields of view

  // The next frame; false after the last one. device_timestamp_us (if given) gets the recorded
  // time in µs. Throws std::runtime_error when the player delivers no frame within
  // frame_timeout, or a frame that check_frame refuses (the reason named).
  bool next(DepthImage& out, std::uint64_t* device_timestamp_us = nullptr);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace motl::xtion
