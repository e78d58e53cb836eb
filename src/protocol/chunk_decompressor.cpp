#include "protocol/chunk_decompressor.hpp"

#include <cstring>

#include <bzlib.h>
#include <lz4frame.h>
#include <zstd.h>

namespace imucal::protocol {

struct ChunkDecompressor::Contexts {
  ZSTD_DCtx* zstd = nullptr;
  LZ4F_dctx* lz4 = nullptr;
  ~Contexts() {
    if (zstd != nullptr) ZSTD_freeDCtx(zstd);
    if (lz4 != nullptr) LZ4F_freeDecompressionContext(lz4);
  }
};

ChunkDecompressor::ChunkDecompressor() : contexts_(std::make_unique<Contexts>()) {
  contexts_->zstd = ZSTD_createDCtx();
  if (LZ4F_isError(LZ4F_createDecompressionContext(&contexts_->lz4, LZ4F_VERSION))) contexts_->lz4 = nullptr;
}

ChunkDecompressor::~ChunkDecompressor() = default;

std::optional<ChunkDecompressor::Method> ChunkDecompressor::method_named(std::string_view name) {
  if (name.empty() || name == "none") return Method::none;
  if (name == "bz2") return Method::bz2;
  if (name == "zstd") return Method::zstd;
  if (name == "lz4") return Method::lz4;
  return std::nullopt;
}

bool ChunkDecompressor::decompress(Method method, std::span<const std::uint8_t> compressed,
                                   std::size_t expected_bytes, std::vector<std::uint8_t>& out) noexcept {
  out.resize(expected_bytes);
  switch (method) {
    case Method::none:
      if (compressed.size() != expected_bytes) return false;
      if (expected_bytes > 0) std::memcpy(out.data(), compressed.data(), expected_bytes);
      return true;
    case Method::zstd: {
      if (contexts_->zstd == nullptr) return false;
      // every frame of the input, one after the other, into exactly the expected size
      const std::size_t n = ZSTD_decompressDCtx(contexts_->zstd, out.data(), out.size(), compressed.data(),
                                                compressed.size());
      return !ZSTD_isError(n) && n == expected_bytes;
    }
    case Method::bz2: {
      // bzip2 streams carry a CRC per block and for the whole stream
      unsigned int length = static_cast<unsigned int>(expected_bytes);
      if (length != expected_bytes) return false;
      const int r = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &length,
                                              const_cast<char*>(reinterpret_cast<const char*>(compressed.data())),
                                              static_cast<unsigned int>(compressed.size()), 0, 0);
      return r == BZ_OK && length == expected_bytes;
    }
    case Method::lz4: {
      if (contexts_->lz4 == nullptr) return false;
      LZ4F_resetDecompressionContext(contexts_->lz4);
      const std::uint8_t* src = compressed.data();
      std::size_t left = compressed.size();
      std::size_t written = 0;
      while (left > 0) {
        std::size_t src_size = left;
        std::size_t dst_size = out.size() - written;
        const std::size_t r =
            LZ4F_decompress(contexts_->lz4, out.data() + written, &dst_size, src, &src_size, nullptr);
        if (LZ4F_isError(r) || (src_size == 0 && dst_size == 0)) return false;
        src += src_size;
        left -= src_size;
        written += dst_size;
        if (left == 0 && r != 0) return false;  // the last frame is incomplete
      }
      return written == expected_bytes;
    }
  }
  return false;
}

}  // namespace imucal::protocol
