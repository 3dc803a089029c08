// The serial N_Vector's arithmetic compiled with this build's optimisation.
//
// Debian 12's SUNDIALS 6.4.1 is built without optimisation: its N_VDotProd_Serial keeps the loop
// index and the running sum on the stack and reloads both for every element (read from the
// shared library's disassembly), and under callgrind the vector operations were 45 % of the
// instructions of the tumbler's steady solve (dot products 18 %, linear sums 20 %). SUNDIALS
// calls every vector operation through the vector's table of function pointers, and a clone
// copies the table, so replacing the arithmetic entries of the vectors segflow creates reaches
// every vector the integrators and GMRES clone from them. The data layout (the serial content) is
// untouched: N_VGetArrayPointer and every other SUNDIALS routine read these vectors as before.
//
// Each operation computes what the SUNDIALS serial vector computes, in the same arithmetic and
// order (sums added in index order; a linear sum with a == b formed as a (x + y), as SUNDIALS
// forms it), so results are bit-identical (for finite values: a NaN's sign bit may differ) and a
// solve takes the same path as with the stock operations. That matters more than it seems: the
// tumbler's steady solve, whose van Leer faces make the Newton model rough, took 41 pseudo steps
// and 10 099 GMRES iterations instead of 26 and 2 091 when only the dot products were summed in
// four interleaved partial sums (last-bit changes; docs/performance.md).
#pragma once

#include <sundials/sundials_nvector.h>

namespace segflow::continuum {

// Replaces the arithmetic operations of a serial vector (N_VNew_Serial) with the compiled ones.
// Throws std::invalid_argument for any other kind of vector.
void use_compiled_serial_ops(N_Vector v);

}  // namespace segflow::continuum
