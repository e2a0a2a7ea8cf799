# confgate_set_warnings(<target>): the project's warning set, PRIVATE so it
# never leaks into consumers.
function(confgate_set_warnings target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wnon-virtual-dtor -Wshadow -Wconversion
    -Wno-sign-conversion -Woverloaded-virtual)
endfunction()
