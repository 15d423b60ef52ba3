// JPEG through libjpeg-turbo. The error manager's error_exit longjmps back to the setjmp in
// JpegDecode (libjpeg's default would call exit()); its message hooks record instead of printing.
// The decoder state lives in the caller's JpegContext, and JpegDecode creates no C++ object with a
// destructor between setjmp and the end of libjpeg use, so the jump skips nothing.
#include <cstdio>  // before jpeglib.h, which needs FILE and size_t
#include <jpeglib.h>

#include <algorithm>
#include <csetjmp>
#include <cstddef>
#include <cstring>
#include <vector>

#include "image_io_internal.h"

namespace eyeinhand::image_io_internal {
namespace {

// A progressive file may hold any number of scans, each one a pass over the whole coefficient
// buffer; libjpeg-turbo's documentation advises a limit against files made of millions of empty
// scans. Real progressive JPEGs have about 10.
constexpr int kMaxJpegScans = 500;

struct JpegContext {
  jpeg_decompress_struct cinfo;
  jpeg_error_mgr err;
  jpeg_progress_mgr progress;
  jmp_buf jump;
  char message[JMSG_LENGTH_MAX + 64] = {0};
  char warning[JMSG_LENGTH_MAX] = {0};
  int warnings = 0;
  const ImageReadOptions* options = nullptr;
};

JpegContext* ContextOf(j_common_ptr c) {
  // err is a member of JpegContext: recover the enclosing object.
  return reinterpret_cast<JpegContext*>(reinterpret_cast<char*>(c->err) - offsetof(JpegContext, err));
}

void JpegErrorExit(j_common_ptr c) {
  JpegContext* ctx = ContextOf(c);
  (*c->err->format_message)(c, ctx->message);
  std::longjmp(ctx->jump, 1);
}

void JpegEmitMessage(j_common_ptr c, int level) {
  if (level >= 0) return;  // trace messages
  JpegContext* ctx = ContextOf(c);
  if (ctx->warnings++ == 0) (*c->err->format_message)(c, ctx->warning);
}

void JpegOutputMessage(j_common_ptr) {}

void JpegProgress(j_common_ptr c) {
  auto* d = reinterpret_cast<j_decompress_ptr>(c);
  if (d->input_scan_number > kMaxJpegScans) {
    JpegContext* ctx = ContextOf(c);
    std::snprintf(ctx->message, sizeof(ctx->message), "more than %d scans in a progressive JPEG",
                  kMaxJpegScans);
    std::longjmp(ctx->jump, 1);
  }
}

// Decodes into *gray (8-bit luma rows); the vector is owned by the caller.
bool JpegDecode(JpegContext* ctx, std::span<const uint8_t> bytes, std::vector<uint8_t>* gray, int* width,
                int* height) {
  jpeg_decompress_struct* cinfo = &ctx->cinfo;
  cinfo->err = jpeg_std_error(&ctx->err);
  ctx->err.error_exit = JpegErrorExit;
  ctx->err.emit_message = JpegEmitMessage;
  ctx->err.output_message = JpegOutputMessage;
  if (setjmp(ctx->jump)) {
    jpeg_destroy_decompress(cinfo);
    return false;
  }
  jpeg_create_decompress(cinfo);
  ctx->progress.progress_monitor = JpegProgress;
  cinfo->progress = &ctx->progress;
  jpeg_mem_src(cinfo, bytes.data(), static_cast<unsigned long>(bytes.size()));
  jpeg_read_header(cinfo, TRUE);
  const std::string why =
      CheckDeclaredSize(cinfo->image_width, cinfo->image_height,
                        static_cast<int64_t>(cinfo->image_width) * cinfo->image_height * cinfo->num_components,
                        static_cast<int64_t>(bytes.size()), /*compressed=*/true, *ctx->options);
  if (!why.empty()) {
    std::snprintf(ctx->message, sizeof(ctx->message), "%s", why.c_str());
    jpeg_destroy_decompress(cinfo);
    return false;
  }
  if (cinfo->jpeg_color_space == JCS_CMYK || cinfo->jpeg_color_space == JCS_YCCK) {
    std::snprintf(ctx->message, sizeof(ctx->message), "CMYK JPEG is not supported (gray or colour only)");
    jpeg_destroy_decompress(cinfo);
    return false;
  }
  // Gray from YCbCr is the decoded luma Y = 0.299 R + 0.587 G + 0.114 B (JFIF); from an RGB JPEG
  // libjpeg applies the same weights.
  cinfo->out_color_space = JCS_GRAYSCALE;
  jpeg_start_decompress(cinfo);
  *width = static_cast<int>(cinfo->output_width);
  *height = static_cast<int>(cinfo->output_height);
  gray->resize(static_cast<size_t>(*width) * *height);
  while (cinfo->output_scanline < cinfo->output_height) {
    JSAMPROW row = gray->data() + static_cast<size_t>(cinfo->output_scanline) * *width;
    jpeg_read_scanlines(cinfo, &row, 1);
  }
  jpeg_finish_decompress(cinfo);
  jpeg_destroy_decompress(cinfo);
  return true;
}

}  // namespace

ImageReadResult DecodeJpeg(std::span<const uint8_t> bytes, const std::string& name, const ImageReadOptions& o) {
  JpegContext ctx;
  ctx.options = &o;
  std::vector<uint8_t> gray;
  int w = 0, h = 0;
  if (!JpegDecode(&ctx, bytes, &gray, &w, &h)) return Failure(name + ": cannot decode JPEG: " + ctx.message);
  // libjpeg decodes a truncated or corrupt stream with a warning and fills in the rest; an image
  // with made-up pixels is refused.
  if (ctx.warnings > 0) return Failure(name + ": corrupt or truncated JPEG: " + ctx.warning);
  ImageReadResult r;
  r.status = Status::kOk;
  r.image = GrayImage(w, h, 255);
  std::copy(gray.begin(), gray.end(), r.image.pixels.begin());
  return r;
}

}  // namespace eyeinhand::image_io_internal
