#include "survey/util/atomic_file.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "survey/util/error.h"
#include "survey/util/same_file.h"

#include "cli/full_disk_support.h"
#include "cli_support.h"
#include "test_support.h"

namespace survey {
namespace {

namespace fs = std::filesystem;
using testing::Slurp;

std::set<std::string> Names(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

TEST(AtomicFile, WritesAndReplaces) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("a.txt");
  WriteTextAtomically(path, "first");
  EXPECT_EQ(Slurp(path), "first");
  WriteTextAtomically(path, "second, longer");
  EXPECT_EQ(Slurp(path), "second, longer");
  WriteTextAtomically(path, "");
  EXPECT_EQ(Slurp(path), "");
  EXPECT_EQ(Names(tmp.path().string()), std::set<std::string>{"a.txt"});
}

TEST(AtomicFile, ModeIsAPlainCreatesOrTheReplacedFiles) {
  testing::TempDir tmp;
  const mode_t old_mask = ::umask(022);
  const std::string path = tmp.Path("a.txt");
  WriteTextAtomically(path, "x");
  EXPECT_EQ(fs::status(path).permissions(), fs::perms(0644));
  fs::permissions(path, fs::perms(0640));
  WriteTextAtomically(path, "y");
  EXPECT_EQ(fs::status(path).permissions(), fs::perms(0640));
  {
    StagedDirectory staged(tmp.Path("dir"));
    staged.Commit();
  }
  EXPECT_EQ(fs::status(tmp.Path("dir")).permissions(), fs::perms(0755));
  ::umask(old_mask);
}

TEST(AtomicFile, TemporaryIsHiddenBesideTheTargetWithItsExtension) {
  testing::TempDir tmp;
  AtomicFile file(tmp.Path("m.yml"));
  const fs::path t(file.temp_path());
  EXPECT_EQ(t.parent_path(), tmp.path());
  EXPECT_EQ(t.filename().string().front(), '.');
  EXPECT_EQ(t.extension(), ".yml");
  EXPECT_TRUE(fs::exists(t));
  file.Discard();
  EXPECT_FALSE(fs::exists(t));
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

TEST(AtomicFile, WriterThatThrowsLeavesTheTargetAsItWas) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("a.txt");
  WriteFile(path, "good");
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](const std::string& temp) {
                                     WriteFile(temp, "half");
                                     throw std::runtime_error("boom");
                                   }),
               OutputError);
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](const std::string& temp) {
                                     WriteFile(temp, "half");
                                     throw InputError("bad input");
                                   }),
               InputError);
  EXPECT_EQ(Slurp(path), "good");
  EXPECT_EQ(Names(tmp.path().string()), std::set<std::string>{"a.txt"});
}

TEST(AtomicFile, UncommittedFileIsRemoved) {
  testing::TempDir tmp;
  {
    AtomicFile file(tmp.Path("a.txt"));
    file.Write("never committed");
  }
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

TEST(AtomicFile, FolderOrMissingFolderIsOutputError) {
  testing::TempDir tmp;
  fs::create_directories(tmp.Path("dir"));
  try {
    WriteTextAtomically(tmp.Path("dir"), "x");
    FAIL();
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WriteTextAtomically(tmp.Path("no/such/a.txt"), "x"), OutputError);
  EXPECT_EQ(Names(tmp.path().string()), std::set<std::string>{"dir"});
  EXPECT_TRUE(fs::is_empty(tmp.Path("dir")));
}

TEST(AtomicFileGroup, NothingIsRenamedUntilEveryFileIsWritten) {
  testing::TempDir tmp;
  WriteFile(tmp.Path("a.txt"), "old a");
  {
    AtomicFileGroup group;
    group.WriteText(tmp.Path("a.txt"), "new a");
    group.WriteText(tmp.Path("b.txt"), "new b");
    EXPECT_THROW(
        group.Write(tmp.Path("c.txt"), [](const std::string&) { throw OutputError("c failed"); }),
        OutputError);
  }
  EXPECT_EQ(Slurp(tmp.Path("a.txt")), "old a");
  EXPECT_EQ(Names(tmp.path().string()), std::set<std::string>{"a.txt"});
  AtomicFileGroup group;
  group.WriteText(tmp.Path("a.txt"), "new a");
  group.WriteText(tmp.Path("b.txt"), "new b");
  group.Commit();
  EXPECT_EQ(Slurp(tmp.Path("a.txt")), "new a");
  EXPECT_EQ(Slurp(tmp.Path("b.txt")), "new b");
  EXPECT_EQ(Names(tmp.path().string()), (std::set<std::string>{"a.txt", "b.txt"}));
}

TEST(StagedDirectory, NewFolderAppearsWholeOrNotAtAll) {
  testing::TempDir tmp;
  const std::string target = tmp.Path("parent/out");
  {
    StagedDirectory staged(target);
    WriteFile(staged.path() + "/one.txt", "1");
    EXPECT_FALSE(fs::exists(target));
  }  // a failure: never committed
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(tmp.path())) << "the parent it made is gone too";
  {
    StagedDirectory staged(target);
    WriteFile(staged.path() + "/one.txt", "1");
    fs::create_directories(staged.path() + "/sub");
    WriteFile(staged.path() + "/sub/two.txt", "2");
    staged.Commit();
  }
  EXPECT_EQ(Slurp(target + "/one.txt"), "1");
  EXPECT_EQ(Slurp(target + "/sub/two.txt"), "2");
  EXPECT_EQ(Names(tmp.Path("parent")), std::set<std::string>{"out"});
}

TEST(StagedDirectory, IntoAnExistingFolderKeepsItsOtherFiles) {
  testing::TempDir tmp;
  const std::string target = tmp.Path("out");
  fs::create_directories(target);
  WriteFile(target + "/mine.txt", "mine");
  WriteFile(target + "/one.txt", "old");
  StagedDirectory staged(target);
  WriteFile(staged.path() + "/one.txt", "new");
  staged.Commit();
  EXPECT_EQ(Slurp(target + "/one.txt"), "new");
  EXPECT_EQ(Slurp(target + "/mine.txt"), "mine");
  EXPECT_EQ(Names(tmp.path().string()), std::set<std::string>{"out"});
}

TEST(StagedDirectory, FileInThePlaceOfTheFolderIsOutputError) {
  testing::TempDir tmp;
  WriteFile(tmp.Path("out"), "a file");
  EXPECT_THROW(StagedDirectory staged(tmp.Path("out")), OutputError);
  EXPECT_EQ(Names(tmp.path().string()), std::set<std::string>{"out"});
}

// A real full disk (a 256 kB tmpfs): the write fails with "No space left on
// device", the target keeps its content and no temporary is left.
TEST(AtomicFile, FullDiskKeepsTheTargetAndLeavesNoTemporary) {
  testing::TempDir tmp;
  testing::TmpfsDisk disk(tmp.Path("disk"), 256 << 10);
  if (!disk.mounted()) GTEST_SKIP() << disk.reason();
  const std::string path = disk.dir() + "/a.txt";
  WriteTextAtomically(path, "good");
  disk.Fill();
  try {
    WriteTextAtomically(path, std::string(100000, 'x'));
    FAIL() << "wrote on a full disk";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_EQ(Slurp(path), "good");
  {
    StagedDirectory staged(disk.dir() + "/scene");
    EXPECT_THROW(WriteTextAtomically(staged.path() + "/x.txt", std::string(100000, 'x')),
                 OutputError);
  }
  EXPECT_EQ(Names(disk.dir()), (std::set<std::string>{"a.txt", "ballast"}));
}

TEST(SameFile, ByInodeNotBySpelling) {
  testing::TempDir tmp;
  const std::string a = tmp.Path("a.txt");
  WriteFile(a, "a");
  WriteFile(tmp.Path("b.txt"), "b");
  fs::create_symlink(a, tmp.Path("link"));
  fs::create_hard_link(a, tmp.Path("hard"));
  EXPECT_TRUE(IsSameFile(a, tmp.Path("link")));
  EXPECT_TRUE(IsSameFile(a, tmp.Path("hard")));
  EXPECT_TRUE(IsSameFile(a, tmp.Path("./a.txt")));
  EXPECT_TRUE(IsSameFile(a, tmp.Path("x/../a.txt")) || !fs::exists(tmp.Path("x")));
  EXPECT_FALSE(IsSameFile(a, tmp.Path("b.txt")));
  EXPECT_FALSE(IsSameFile(a, tmp.Path("missing")));
  try {
    CheckOutputsAreNotInputs({{"-o", "-"}, {"-o", tmp.Path("link")}}, {{"--db", a}});
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_EQ(std::string(e.what()),
              "-o " + tmp.Path("link") + " is the same file as --db " + a +
                  ": refusing to overwrite an input");
  }
  EXPECT_NO_THROW(CheckOutputsAreNotInputs({{"-o", tmp.Path("b.txt")}, {"-o", tmp.Path("new")}},
                                           {{"--db", a}, {"--x", ""}}));
}

// A killed writer's temporary (no flock held any more) is removed; a live
// writer's is kept, and other files beside the target too.
TEST(AtomicFile, RemoveStaleTemporariesKeepsLiveOnes) {
  testing::TempDir tmp;
  const std::string path = tmp.Path("out.gpkg");
  const std::string other = tmp.Path(".out.gpkg.notes");
  std::ofstream(other) << "not a temporary";
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    AtomicFile file(path);
    file.Write("half");
    const char c = 'x';
    if (write(pipe_fds[1], &c, 1) != 1) _exit(1);
    pause();  // killed here, the temporary left behind
    _exit(0);
  }
  char c = 0;
  ASSERT_EQ(read(pipe_fds[0], &c, 1), 1);
  {
    AtomicFile live(path);
    EXPECT_EQ(testing::TemporariesOf(path), 3);  // with the notes
    // The child's temporary is locked while it lives: nothing removed.
    EXPECT_EQ(RemoveStaleTemporaries(path), 0);
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    EXPECT_EQ(testing::TemporariesOf(path), 3);  // with the notes
    EXPECT_EQ(RemoveStaleTemporaries(path), 1);  // the killed one's
    EXPECT_EQ(testing::TemporariesOf(path), 2);  // ours and the notes
    EXPECT_TRUE(fs::exists(live.temp_path()));
    live.Write("whole");
    live.Commit();
  }
  EXPECT_EQ(testing::TemporariesOf(path), 1);  // the notes, kept
  EXPECT_TRUE(fs::exists(other));
  EXPECT_EQ(testing::Slurp(path), "whole");
  close(pipe_fds[0]);
  close(pipe_fds[1]);
}

}  // namespace
}  // namespace survey
