// Which clients get gzip, which bodies are worth it, and that the stream is real gzip.
#include "qp/server/compression.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <random>

namespace {

using qp::server::accepts_gzip;
using qp::server::compressible_type;

std::string gunzip(const std::string& data) {
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  std::string out;
  char buf[16384];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = static_cast<uInt>(data.size());
  int rc = Z_OK;
  while (rc == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
  }
  EXPECT_EQ(rc, Z_STREAM_END);
  inflateEnd(&z);
  return out;
}

TEST(Compression, accepts_gzip_by_name_wildcard_and_q_value) {
  EXPECT_TRUE(accepts_gzip("gzip"));
  EXPECT_TRUE(accepts_gzip("br, gzip"));
  EXPECT_TRUE(accepts_gzip("gzip, deflate, br, zstd"));  // what browsers send
  EXPECT_TRUE(accepts_gzip("GZIP;q=0.5"));
  EXPECT_TRUE(accepts_gzip("x-gzip"));
  EXPECT_TRUE(accepts_gzip("br;q=1.0, *;q=0.1"));
  EXPECT_TRUE(accepts_gzip(" deflate , gzip ; q=1 "));
  EXPECT_FALSE(accepts_gzip(""));
  EXPECT_FALSE(accepts_gzip("br"));
  EXPECT_FALSE(accepts_gzip("identity"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0"));
  EXPECT_FALSE(accepts_gzip("gzip;q=0.000, br"));
  EXPECT_FALSE(accepts_gzip("*;q=1, gzip;q=0"));  // naming gzip wins over the wildcard
  EXPECT_FALSE(accepts_gzip("*;q=0"));
  EXPECT_FALSE(accepts_gzip("gzip;q=high"));
  EXPECT_FALSE(accepts_gzip("gzip;q=2"));
  EXPECT_FALSE(accepts_gzip("gzipper"));
}

TEST(Compression, text_types_are_compressible) {
  for (const char* t :
       {"application/json", "application/json; charset=utf-8", "text/plain; charset=utf-8",
        "image/svg+xml", "text/html; charset=utf-8", "text/javascript; charset=utf-8", "text/css",
        "application/problem+json", "application/javascript", "Application/JSON"}) {
    EXPECT_TRUE(compressible_type(t)) << t;
  }
  for (const char* t : {"image/png", "application/octet-stream", "application/wasm", "",
                        "application/+json", "image/x-icon"}) {
    EXPECT_FALSE(compressible_type(t)) << t;
  }
}

TEST(Compression, gzip_round_trips_and_shrinks_text) {
  std::string text;
  for (int i = 0; i < 20000; ++i) text += "v " + std::to_string(i * 0.25) + " 0.5 0\n";
  auto packed = qp::server::gzip(text, 1);
  ASSERT_TRUE(packed);
  EXPECT_EQ(static_cast<unsigned char>((*packed)[0]), 0x1f);  // the gzip magic
  EXPECT_EQ(static_cast<unsigned char>((*packed)[1]), 0x8b);
  EXPECT_LT(packed->size(), text.size() / 3);
  EXPECT_EQ(gunzip(*packed), text);
  // Incompressible bytes and the empty string round-trip too.
  std::mt19937 rng(7);
  std::string noise(50000, '\0');
  for (auto& c : noise) c = static_cast<char>(rng());
  auto packed_noise = qp::server::gzip(noise, 1);
  ASSERT_TRUE(packed_noise);
  EXPECT_EQ(gunzip(*packed_noise), noise);
  auto empty = qp::server::gzip("", 1);
  ASSERT_TRUE(empty);
  EXPECT_EQ(gunzip(*empty), "");
}

}  // namespace
