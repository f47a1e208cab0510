#include "framework/packed.h"

#include <istream>
#include <memory>
#include <ostream>
#include <stdexcept>
#include <string>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <zstd.h>

namespace mf {

namespace {
void check(std::size_t code, const char* what) {
  if (ZSTD_isError(code)) throw std::runtime_error(std::string(what) + ": " + ZSTD_getErrorName(code));
}
}  // namespace

PackedInfo write_packed(const Value& value, std::ostream& out) {
  std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> cctx(ZSTD_createCCtx(), &ZSTD_freeCCtx);
  // zstd's fast mode (negative levels): a registration's volumes are mostly noisy floats, which no level
  // shrinks much, and its stores sit between its nodes. Level 1 -> -5: realreg case A's register_mono
  // cache 719 -> 841 MB and its stores 1.05 -> 0.52 s of 10 s; bench_framework's 64 MiB noise volume
  // store 0.066 -> 0.037 s, load 0.195 -> 0.165 s (bench/RESULTS.md).
  check(ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_compressionLevel, -5), "zstd level");
  check(ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_checksumFlag, 1), "zstd checksum");
  // Volumes of hundreds of MB take a second per core to compress: zstd's workers (one per thread of the
  // run's budget) share it. A libzstd built without threads refuses the setting; then it runs on one.
  const int workers = tbb::this_task_arena::max_concurrency();
  if (workers > 1) (void)ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_nbWorkers, workers);
  std::string buf(ZSTD_CStreamOutSize(), '\0');
  PackedInfo info;
  Checksum sum;
  auto emit = [&](std::size_t n) {
    out.write(buf.data(), static_cast<std::streamsize>(n));
    sum.update(buf.data(), n);
    info.packed_size += n;
  };
  auto feed = [&](const char* p, std::size_t n, ZSTD_EndDirective mode) {
    ZSTD_inBuffer in{p, n, 0};
    for (;;) {
      ZSTD_outBuffer o{buf.data(), buf.size(), 0};
      std::size_t left = ZSTD_compressStream2(cctx.get(), &o, &in, mode);
      check(left, "zstd compress");
      emit(o.pos);
      if (mode == ZSTD_e_end ? left == 0 : in.pos == in.size) break;
    }
  };
  ByteWriter w([&](const char* p, std::size_t n) { feed(p, n, ZSTD_e_continue); });
  value.encode(w);
  w.flush();
  feed(nullptr, 0, ZSTD_e_end);
  info.raw_size = w.bytes_written();
  info.checksum = sum.value();
  if (!out) throw std::runtime_error("write failed (disk full?)");
  return info;
}

ValuePtr read_packed(std::istream& in, const PackedInfo& info, const std::function<ValuePtr(ByteReader&)>& decode) {
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> dctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
  std::string inbuf(ZSTD_DStreamInSize(), '\0');
  ZSTD_inBuffer zin{inbuf.data(), 0, 0};
  std::uint64_t packed_left = info.packed_size;
  Checksum sum;
  bool frame_done = false;
  // Decompresses straight into the destination the decoder asks for (e.g. a volume's own vector).
  auto source = [&](char* dst, std::size_t n) -> std::size_t {
    ZSTD_outBuffer out{dst, n, 0};
    while (out.pos < out.size && !frame_done) {
      if (zin.pos == zin.size) {
        if (packed_left == 0) break;
        std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(inbuf.size(), packed_left));
        in.read(inbuf.data(), static_cast<std::streamsize>(k));
        if (static_cast<std::size_t>(in.gcount()) != k) throw std::runtime_error("file is truncated");
        sum.update(inbuf.data(), k);
        packed_left -= k;
        zin = {inbuf.data(), k, 0};
      }
      std::size_t r = ZSTD_decompressStream(dctx.get(), &out, &zin);
      check(r, "zstd decompress");
      if (r == 0) frame_done = true;
    }
    return out.pos;
  };
  ByteReader reader(source, info.raw_size);
  ValuePtr value = decode(reader);
  if (!reader.done()) throw std::runtime_error("decoded value is shorter than stored");
  // Drain the frame end (its checksum) and the rest of the packed bytes for our own checksum.
  char tail[64];
  while (!frame_done && source(tail, sizeof tail) > 0) {
  }
  while (packed_left > 0) {
    std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(inbuf.size(), packed_left));
    in.read(inbuf.data(), static_cast<std::streamsize>(k));
    if (static_cast<std::size_t>(in.gcount()) != k) throw std::runtime_error("file is truncated");
    sum.update(inbuf.data(), k);
    packed_left -= k;
  }
  if (sum.value() != info.checksum) throw std::runtime_error("checksum mismatch");
  return value;
}

}  // namespace mf
