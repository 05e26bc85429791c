#include "ik6r/server/static_files.hpp"

#include <fstream>

#include <gtest/gtest.h>

namespace fs = std::filesystem;
using ik6r::server::mimeType;
using ik6r::server::resolveStaticPath;

namespace {

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    base = fs::temp_directory_path() / ("ik6r-static-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    root = base / "web";
    fs::create_directories(root / "js");
    std::ofstream(root / "index.html") << "<html>";
    std::ofstream(root / "js" / "app.js") << "export {}";
    std::ofstream(base / "secret.txt") << "secret";
    fs::create_symlink(base / "secret.txt", root / "link.txt");
  }
  void TearDown() override { fs::remove_all(base); }
  fs::path base, root;
};

TEST_F(StaticFiles, ServesFilesAndIndex) {
  EXPECT_EQ(resolveStaticPath(root, "/"), fs::canonical(root / "index.html"));
  EXPECT_EQ(resolveStaticPath(root, "/js/app.js?v=1"), fs::canonical(root / "js/app.js"));
  EXPECT_EQ(resolveStaticPath(root, "/js/%61pp.js"), fs::canonical(root / "js/app.js"));
  EXPECT_FALSE(resolveStaticPath(root, "/missing.js"));
  EXPECT_FALSE(resolveStaticPath(root, "/js"));  // a directory without index.html
}

TEST_F(StaticFiles, NeverLeavesTheRoot) {
  for (const char* t : {"/../secret.txt", "/%2e%2e/secret.txt", "/js/../../secret.txt", "/..%2fsecret.txt",
                        "/link.txt", "/js/..\\..\\secret.txt", "/%00", "/%zz", "secret.txt", ""})
    EXPECT_FALSE(resolveStaticPath(root, t)) << t;
}

TEST(MimeType, ByExtension) {
  EXPECT_EQ(mimeType("a/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(mimeType("a/b.JS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mimeType("x.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mimeType("x.json"), "application/json");
  EXPECT_EQ(mimeType("x.svg"), "image/svg+xml");
  EXPECT_EQ(mimeType("x.bin"), "application/octet-stream");
}

}  // namespace
