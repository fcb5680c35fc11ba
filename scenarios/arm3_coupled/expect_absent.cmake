# Passes when none of FBSIM_PATHS (a ;-list of paths or glob patterns, e.g. a staging
# folder's name pattern) exists: a failed run must leave no outputs.
foreach(p ${FBSIM_PATHS})
  file(GLOB _matches LIST_DIRECTORIES true "${p}")
  if(_matches)
    message(FATAL_ERROR "'${_matches}' exists, but a failed run must leave nothing behind")
  endif()
endforeach()
