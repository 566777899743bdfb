# Warnings for the targets we compile ourselves (the headers are checked through them).
function(frethand_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(FRETHAND_NATIVE)
    target_compile_options(${target} PRIVATE -march=native)
  endif()
endfunction()
