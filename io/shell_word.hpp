// Words for a POSIX shell, for the command lines segflow writes (job scripts, a LAMMPS run).
#pragma once

#include <string>

namespace segflow::io {

// A word a shell reads back as `v`: single-quoted, each of its own single quotes closed, escaped
// and reopened ('\'').
inline std::string shell_word(const std::string& v) {
  std::string q = "'";
  for (char c : v) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The same word inside a double-quoted string that a shell runs again (sbatch --wrap="..."): the
// characters double quotes still expand are escaped.
inline std::string wrapped_shell_word(const std::string& v) {
  std::string q;
  for (char c : shell_word(v)) {
    if (c == '"' || c == '$' || c == '`' || c == '\\') q += '\\';
    q += c;
  }
  return q;
}

}  // namespace segflow::io
