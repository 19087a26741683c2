// The page's files are served from its folder and from nowhere else.
#include <gtest/gtest.h>

#include <fstream>

#include "static_files.hpp"
#include "temp_folder.hpp"

namespace mcrsim::web {
namespace {

namespace fs = std::filesystem;

struct Page {
  fs::path root, outside;
  Page() {
    const fs::path base = test::fresh_folder("static_files");
    root = base / "page";
    outside = base / "secret.txt";
    fs::create_directories(root / "js");
    std::ofstream(root / "index.html") << "<html></html>";
    std::ofstream(root / "js" / "main.js") << "export {};";
    std::ofstream(outside) << "secret";
    fs::create_symlink(outside, root / "link.txt");
    fs::create_directory_symlink(base, root / "up");
  }
};

TEST(StaticFiles, ServesTheFolder) {
  const Page page;
  EXPECT_EQ(resolve_static_file(page.root, "/"), fs::canonical(page.root / "index.html"));
  EXPECT_EQ(resolve_static_file(page.root, "/index.html?x=1#top"), fs::canonical(page.root / "index.html"));
  EXPECT_EQ(resolve_static_file(page.root, "/js/main.js"), fs::canonical(page.root / "js" / "main.js"));
  EXPECT_EQ(resolve_static_file(page.root, "//js//main.js"), fs::canonical(page.root / "js" / "main.js"));
  EXPECT_EQ(resolve_static_file(page.root, "/js/m%61in.js"), fs::canonical(page.root / "js" / "main.js"));
}

TEST(StaticFiles, NoPathTraversal) {
  const Page page;
  for (const char* target :
       {"/../secret.txt", "/js/../../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt",
        "/js/..%2f..%2fsecret.txt", "/..\\secret.txt", "/js/./main.js", "/link.txt", "/up/secret.txt",
        "/index.html%00.js", "/%zz", "/%2", "secret.txt", "", "/missing.js", "/js"}) {
    EXPECT_FALSE(resolve_static_file(page.root, target).has_value()) << target;
  }
  EXPECT_FALSE(resolve_static_file(page.root / "absent", "/").has_value());
}

TEST(StaticFiles, ContentTypes) {
  EXPECT_EQ(content_type("a/index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type("main.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type("style.css"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type("x.bin"), "application/octet-stream");
}

}  // namespace
}  // namespace mcrsim::web
