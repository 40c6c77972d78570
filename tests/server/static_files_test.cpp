#include "qp/server/static_files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

namespace {

namespace fs = std::filesystem;
using qp::server::resolve_static;

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() / ("qp_static_" + std::to_string(::getpid()));
    fs::remove_all(base_);
    root_ = base_ / "web";
    fs::create_directories(root_ / "js");
    write(root_ / "index.html", "<html></html>");
    write(root_ / "js" / "app.js", "let x;");
    write(root_ / ".hidden", "h");
    write(base_ / "secret.txt", "secret");
    fs::create_symlink(base_ / "secret.txt", root_ / "escape.txt");
  }
  void TearDown() override { fs::remove_all(base_); }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  fs::path base_, root_;
};

TEST_F(StaticFiles, serves_files_and_folder_index) {
  EXPECT_EQ(resolve_static(root_, "/"), fs::canonical(root_ / "index.html"));
  EXPECT_EQ(resolve_static(root_, "/index.html"), fs::canonical(root_ / "index.html"));
  EXPECT_EQ(resolve_static(root_, "/js/app.js"), fs::canonical(root_ / "js/app.js"));
  EXPECT_EQ(resolve_static(root_, "//js//./app.js"), fs::canonical(root_ / "js/app.js"));
  EXPECT_FALSE(resolve_static(root_, "/js/"));  // no index.html there
  EXPECT_FALSE(resolve_static(root_, "/missing.css"));
}

TEST_F(StaticFiles, refuses_traversal) {
  // Paths arrive percent-decoded, so "%2e%2e" is ".." here; double-encoded stays literal.
  for (const char* path : {"/../secret.txt", "/js/../../secret.txt", "/..", "/js/..",
                           "/../web/index.html", "/..\\secret.txt", "/js\\..\\..\\secret.txt",
                           "/.hidden", "/escape.txt", "/%2e%2e/secret.txt"}) {
    EXPECT_FALSE(resolve_static(root_, path)) << path;
  }
  EXPECT_FALSE(resolve_static(root_, std::string_view("/index.html\0.png", 16)));
  EXPECT_FALSE(resolve_static(base_ / "nope", "/index.html"));
  EXPECT_FALSE(resolve_static("", "/index.html"));
}

TEST(ContentType, by_extension) {
  using qp::server::content_type_for;
  EXPECT_EQ(content_type_for("a/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type_for("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type_for("s.CSS"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type_for("i.svg"), "image/svg+xml");
  EXPECT_EQ(content_type_for("i.png"), "image/png");
  EXPECT_EQ(content_type_for("blob"), "application/octet-stream");
}

}  // namespace
