// Decompression of a container's chunk (MCAP: "zstd" or "lz4" frames; ROS 1 bags: "bz2" or
// "lz4"; or none), in one call
// once the whole chunk is there, so that what a chunk decodes to never depends on how its
// bytes arrived. Debian's libzstd, liblz4 (frame API) and libbz2.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace imucal::protocol {

class ChunkDecompressor {
 public:
  enum class Method : std::uint8_t { none, zstd, lz4, bz2 };

  ChunkDecompressor();
  ~ChunkDecompressor();
  ChunkDecompressor(const ChunkDecompressor&) = delete;
  ChunkDecompressor& operator=(const ChunkDecompressor&) = delete;

  // "" or "none", "zstd", "lz4", "bz2"; empty for another name.
  static std::optional<Method> method_named(std::string_view name);

  // `compressed` decoded into `out` (resized to what it holds). True only when every input
  // byte belongs to valid frames and they decode to exactly `expected_bytes`.
  bool decompress(Method method, std::span<const std::uint8_t> compressed, std::size_t expected_bytes,
                  std::vector<std::uint8_t>& out) noexcept;

 private:
  struct Contexts;
  std::unique_ptr<Contexts> contexts_;
};

}  // namespace imucal::protocol
