# demea_strict_warnings(target): strict warnings for DEMEA's own code (never third-party headers,
# which are included as SYSTEM). DEMEA_WERROR turns them into errors (the dev preset does).
function(demea_strict_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wcast-align -Woverloaded-virtual)
  # -Wnull-dereference is left out: at -O2 it reports false positives inside libstdc++ (streambuf).
  if(DEMEA_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
