#pragma once
// Answer compression, decided by the server rather than by cpp-httplib: gzip at zlib's
// fastest level for text bodies above a few kilobytes, when the client accepts it. (Debian's
// cpp-httplib would pick Brotli at quality 11 for any client that accepts br, which takes
// seconds for a large mesh; the server keeps the library's own compression off the path.)

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace qp::server {

/// Bodies shorter than this are sent as they are: compressing them saves less than it costs.
inline constexpr std::size_t kCompressMinBytes = 4096;

/// True when an Accept-Encoding header value accepts gzip: `gzip` (or `x-gzip`) with a
/// q-value above 0, or `*` with one when gzip is not named. Case-insensitive; an empty or
/// absent header accepts nothing.
bool accepts_gzip(std::string_view accept_encoding);

/// True for the types worth compressing: text/*, application/json and application/*+json,
/// image/svg+xml, application/javascript (any parameters).
bool compressible_type(std::string_view content_type);

/// `data` as a gzip stream (RFC 1952) at zlib level `level` (1 = fastest); nullopt if zlib
/// fails.
std::optional<std::string> gzip(std::string_view data, int level = 1);

}  // namespace qp::server
