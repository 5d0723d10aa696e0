#include "imdial/formats/hash.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace imdial {
namespace {

TEST(Sha256, KnownVectors) {
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  testing::TempDir dir;
  testing::spit(dir / "f", "abc");
  EXPECT_EQ(*sha256_file(dir / "f"), sha256_hex("abc"));
  EXPECT_FALSE(sha256_file(dir / "missing").ok());
}

TEST(Base64, RoundTripsAllLengthsAndBytes) {
  std::string bytes;
  for (int i = 0; i < 300; ++i) {
    auto enc = base64_encode(bytes);
    EXPECT_EQ(enc.size() % 4, 0u);
    auto dec = base64_decode(enc);
    ASSERT_TRUE(dec.ok());
    ASSERT_EQ(*dec, bytes);
    bytes.push_back(static_cast<char>(i * 37));
  }
  EXPECT_EQ(base64_encode("Man"), "TWFu");
  EXPECT_EQ(base64_encode("Ma"), "TWE=");
  EXPECT_FALSE(base64_decode("abc").ok());
  EXPECT_FALSE(base64_decode("a*==").ok());
}

TEST(Fnv1a, PublishedVectorsAndAnyBasis) {
  // The FNV authors' test vectors for 64-bit FNV-1a.
  EXPECT_EQ(fnv1a_64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a_64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a_64("foobar"), 0x85944171f73967e8ULL);
  // Another basis: the runtime's seeds start from one (runtime/src/users.cc).
  EXPECT_EQ(fnv1a_64("", 42), 42u);
  EXPECT_EQ(fnv1a_64("foobar", 1469598103934665603ULL), 0x88fad7c0a8ff07f2ULL);
  // Bytes above 0x7f count as unsigned.
  EXPECT_EQ(fnv1a_64("\xff"), (kFnv1aOffsetBasis ^ 0xffULL) * 0x100000001b3ULL);
}

}  // namespace
}  // namespace imdial
