// SHA-256 against FIPS 180-4 / NIST test vectors, the SHA-NI path against
// the portable one, and files against sha256sum.
#include "survey/ingest/sha256.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "test_support.h"

namespace survey::ingest {
namespace {

TEST(Sha256, NistVectors) {
  EXPECT_EQ(Sha256Hex("", 0), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256Hex("abc", 3),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  const std::string two = "abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq";
  EXPECT_EQ(Sha256Hex(two.data(), two.size()),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string million(1000000, 'a');
  EXPECT_EQ(Sha256Hex(million.data(), million.size()),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, AcceleratedEqualsPortableAtEveryLength) {
  std::string data;
  for (int i = 0; i < 1000; ++i) data += static_cast<char>((i * 131 + 7) & 0xff);
  for (size_t n = 0; n <= data.size(); n += 7) {
    EXPECT_EQ(Sha256Hex(data.data(), n), internal::PortableSha256Hex(data.data(), n)) << n;
  }
}

TEST(Sha256, FileEqualsSha256sum) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("data.bin");
  {
    std::ofstream out(path, std::ios::binary);
    for (int i = 0; i < 3'000'001; ++i) out.put(static_cast<char>((i * 2654435761u) >> 24));
  }
  int64_t size = 0;
  const std::string ours = Sha256OfFile(path, &size);
  EXPECT_EQ(size, 3'000'001);
  if (std::system("which sha256sum >/dev/null 2>&1") != 0) GTEST_SKIP() << "no sha256sum";
  const std::string cmd = "sha256sum " + path + " >" + tmp.Path("sum.txt");
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream in(tmp.Path("sum.txt"));
  std::string theirs;
  in >> theirs;
  EXPECT_EQ(ours, theirs);
}

}  // namespace
}  // namespace survey::ingest
