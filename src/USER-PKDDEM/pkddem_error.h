/* pkddem: an error found by one rank only. */
#ifndef LMP_PKDDEM_ERROR_H
#define LMP_PKDDEM_ERROR_H

#include "comm.h"
#include "error.h"
#include "lammps.h"

#include <cstdio>
#include <string>
#include <utility>

namespace LAMMPS_NS {

// error->one, whose message LAMMPS prints only on a rank with a screen (rank 0): a rank without
// one writes it to stderr first, so that it is not lost when the job aborts.
template <typename... Args>
[[noreturn]] void pkddem_error_one(LAMMPS *lmp, const std::string &file, int line,
                                   const std::string &format, Args &&...args)
{
  const std::string message = fmt::format(fmt::runtime(format), std::forward<Args>(args)...);
  if (!lmp->screen) {
    fprintf(stderr, "ERROR on proc %d: %s\n", lmp->comm->me, message.c_str());
    fflush(stderr);
  }
  lmp->error->one(file, line, message);
}

}    // namespace LAMMPS_NS

#endif
