# confgate_set_warnings(<target>): the project's warning set, PRIVATE so it
# never leaks into consumers.
function(confgate_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wnon-virtual-dtor -Wshadow -Wconversion
    -Wno-sign-conversion -Woverloaded-virtual
    # GCC 12 reports false -Wrestrict overlaps inside std::string operator+
    # (GCC bug 105329); the warning is noise there, not a finding.
    $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)
endfunction()
