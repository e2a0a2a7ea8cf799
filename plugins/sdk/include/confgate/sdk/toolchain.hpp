// The toolchain a translation unit is compiled with, as one string. The
// plugin interfaces pass C++ objects (ParameterSet's std::string and
// std::map, vtables): a library built with another compiler, standard
// library or dual-ABI setting can pass the ABI number and still crash.
// Every plugin library records this tag and the loader refuses a mismatch.
#pragma once

#include <cstddef>  // defines the standard library's version macros

#define CONFGATE_SDK_VERSION "3"

#define CONFGATE_STRINGIFY_(x) #x
#define CONFGATE_STRINGIFY(x) CONFGATE_STRINGIFY_(x)

#if defined(__clang__)
#define CONFGATE_TOOLCHAIN_COMPILER "clang-" CONFGATE_STRINGIFY(__clang_major__)
#elif defined(__GNUC__)
#define CONFGATE_TOOLCHAIN_COMPILER "gcc-" CONFGATE_STRINGIFY(__GNUC__)
#else
#define CONFGATE_TOOLCHAIN_COMPILER "unknown-compiler"
#endif

#if defined(_LIBCPP_VERSION)
#define CONFGATE_TOOLCHAIN_STDLIB "libc++"
#elif defined(__GLIBCXX__)
#if _GLIBCXX_USE_CXX11_ABI
#define CONFGATE_TOOLCHAIN_STDLIB "libstdc++/cxx11-abi"
#else
#define CONFGATE_TOOLCHAIN_STDLIB "libstdc++/old-abi"
#endif
#else
#define CONFGATE_TOOLCHAIN_STDLIB "unknown-stdlib"
#endif

/// e.g. "gcc-12;libstdc++/cxx11-abi;sdk-2". Compiler families share the
/// Itanium C++ ABI, so only the standard library, its dual-ABI flag and the
/// SDK version must agree; the compiler part is reported, not compared.
#define CONFGATE_TOOLCHAIN_TAG CONFGATE_TOOLCHAIN_COMPILER ";" CONFGATE_TOOLCHAIN_STDLIB ";sdk-" CONFGATE_SDK_VERSION
