#pragma once
// NumPy .npy files (format versions 1.0 to 3.0), read and written in rows, so that a file of any
// size streams through in constant memory: the header is read (or written, with the shape known
// up front) once, then whole rows go through a caller's buffer. Little-endian, C order only
// (what numpy.save writes by default); anything else is refused with a one-line reason, a
// Failure (result.hpp) whose message is "<path>: <reason>": a file that cannot be read is bad
// input (exit code 2), one that cannot be written a runtime failure (exit code 1).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "result.hpp"

namespace ik6r::cli {

struct NpyHeader {
  std::string descr;               // "<f8", "<f4", "|u1", "<i1", ...
  std::vector<std::size_t> shape;  // shape[0] is the row count
  std::size_t itemSize() const;    // bytes of one element
  std::size_t rowItems() const;    // elements of one row (product of shape[1..])
  std::string shapeText() const;   // "(N, 3, 4)"
};

class NpyReader {
 public:
  // Opens `path` and reads its header; a Failure for a file that is not a readable .npy.
  static Result<NpyReader> open(const std::string& path);
  ~NpyReader();
  NpyReader(NpyReader&& other) noexcept;
  NpyReader(const NpyReader&) = delete;
  NpyReader& operator=(const NpyReader&) = delete;
  NpyReader& operator=(NpyReader&&) = delete;
  const NpyHeader& header() const noexcept { return header_; }
  std::size_t rows() const noexcept { return header_.shape.empty() ? 0 : header_.shape[0]; }
  // Reads the next `count` rows into `out` (count * rowItems() * itemSize() bytes); a Failure
  // on a short file.
  Result<> read(void* out, std::size_t count);

 private:
  explicit NpyReader(const std::string& path) : path_(path) {}
  Result<> readHeader();
  std::string path_;
  std::FILE* f_ = nullptr;
  NpyHeader header_;
  std::size_t left_ = 0;
};

class NpyWriter {
 public:
  // Creates `path` and writes the header for `shape` at once; rows follow with write(). A
  // Failure on I/O errors.
  static Result<NpyWriter> create(const std::string& path, const std::string& descr, const std::vector<std::size_t>& shape);
  ~NpyWriter();
  NpyWriter(NpyWriter&& other) noexcept;
  NpyWriter(const NpyWriter&) = delete;
  NpyWriter& operator=(const NpyWriter&) = delete;
  NpyWriter& operator=(NpyWriter&&) = delete;
  Result<> write(const void* data, std::size_t count);  // `count` rows
  // Flushes and closes; a Failure if fewer rows were written than the header says, or on I/O
  // errors.
  Result<> close();

 private:
  explicit NpyWriter(const std::string& path) : path_(path) {}
  std::string path_;
  std::FILE* f_ = nullptr;
  NpyHeader header_;
  std::size_t written_ = 0;
};

}  // namespace ik6r::cli
