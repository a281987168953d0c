// SHA-256 against the FIPS 180-4 example messages (NIST CSRC examples), incremental updates
// across block boundaries, and streamed file hashing.
#include "core/sha256.h"

#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "core/error.h"

namespace tagforge {
namespace {

const std::string kAbc = "abc";
const std::string k448 = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
const std::string k896 =
    "abcdefghbcdefghicdefghijdefghijkefghijklfghijklmghijklmnhijklmnoijklmnopjklmnopqklmnopqrlmnopqrsmnopqrstnopqrstu";

TEST(Sha256, FipsAbc) {
  EXPECT_EQ(sha256Hex(kAbc), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Sha256, FipsEmptyString) {
  EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Sha256, Fips448BitMessage) {
  ASSERT_EQ(k448.size() * 8, 448u);
  EXPECT_EQ(sha256Hex(k448), "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST(Sha256, Fips896BitMessage) {
  ASSERT_EQ(k896.size() * 8, 896u);
  EXPECT_EQ(sha256Hex(k896), "cf5b16a778af8380036ce59e7b0492370b249b11e8f07a51afac45037afee9d1");
}

TEST(Sha256, FipsOneMillionA) {
  EXPECT_EQ(sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalUpdatesMatchOneShotAtEverySplit) {
  // Messages around the padding boundaries (55, 56, 63, 64, 65 bytes) split at every position.
  for (size_t len : {0u, 1u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 128u, 200u}) {
    std::string msg(len, '\0');
    for (size_t i = 0; i < len; ++i) msg[i] = static_cast<char>((i * 37 + 11) & 0xff);
    const std::string expected = sha256Hex(msg);
    for (size_t cut = 0; cut <= len; ++cut) {
      Sha256 h;
      h.update(std::string_view(msg).substr(0, cut));
      h.update(std::string_view(msg).substr(cut));
      EXPECT_EQ(h.hexDigest(), expected) << "len " << len << " cut " << cut;
    }
  }
  // One byte at a time.
  Sha256 h;
  for (char c : std::string(1000000, 'a')) h.update(&c, 1);
  EXPECT_EQ(h.hexDigest(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, ResetStartsOver) {
  Sha256 h;
  h.update("garbage");
  (void)h.digest();
  EXPECT_THROW(h.update("x"), InternalError);
  h.reset();
  h.update(kAbc);
  EXPECT_EQ(h.hexDigest(), sha256Hex(kAbc));
}

class Sha256File : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> n{0};
    dir_ = std::filesystem::temp_directory_path() /
           ("tagforge_sha256_test_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string write(const std::string& name, const std::string& contents) {
    const auto p = (dir_ / name).string();
    std::ofstream(p, std::ios::binary) << contents;
    return p;
  }
  std::filesystem::path dir_;
};

TEST_F(Sha256File, StreamedFileMatchesVectors) {
  EXPECT_EQ(sha256FileHex(write("empty", "")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256FileHex(write("abc", kAbc)), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Larger than the read chunk, not a multiple of it.
  EXPECT_EQ(sha256FileHex(write("million", std::string(1000000, 'a'))),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  // Binary bytes, including NUL and CR/LF, are hashed as they are.
  std::string bin;
  for (int i = 0; i < 300000; ++i) bin += static_cast<char>((i * 131) & 0xff);
  EXPECT_EQ(sha256FileHex(write("bin", bin)), sha256Hex(bin));
}

TEST_F(Sha256File, MissingFileIsInputErrorNamingIt) {
  const std::string p = (dir_ / "nope.stl").string();
  try {
    (void)sha256FileHex(p);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p);
    EXPECT_NE(e.message().find("cannot open"), std::string::npos) << e.message();
  }
}

TEST(Sha256, HexFormCheck) {
  EXPECT_TRUE(isSha256Hex(sha256Hex(kAbc)));
  EXPECT_FALSE(isSha256Hex(""));
  EXPECT_FALSE(isSha256Hex("BA7816BF8F01CFEA414140DE5DAE2223B00361A396177A9CB410FF61F20015AD"));
  EXPECT_FALSE(isSha256Hex(sha256Hex(kAbc).substr(1)));
}

}  // namespace
}  // namespace tagforge
