# Passes when FBSIM_VIDEO decodes (ffprobe -count_frames, installed with ffmpeg from
# scripts/packages.txt) to as many frames as FBSIM_FRAMES holds frame_*.png files, each
# FBSIM_WIDTH x FBSIM_HEIGHT: the --video of a scenario binary works end to end.
find_program(FFPROBE ffprobe)
if(NOT FFPROBE)
  message(FATAL_ERROR "ffprobe not found: scripts/setup.sh installs ffmpeg (scripts/packages.txt), which brings it")
endif()
if(NOT EXISTS "${FBSIM_VIDEO}")
  message(FATAL_ERROR "no video at '${FBSIM_VIDEO}' (did the run before this test fail?)")
endif()
file(GLOB frames "${FBSIM_FRAMES}/frame_*.png")
list(LENGTH frames n_frames)
if(n_frames LESS 2)
  message(FATAL_ERROR "'${FBSIM_FRAMES}' holds ${n_frames} frames, expected a few")
endif()
execute_process(COMMAND ${FFPROBE} -v error -select_streams v:0 -count_frames
                        -show_entries stream=width,height,pix_fmt,nb_read_frames -of default=noprint_wrappers=1
                        ${FBSIM_VIDEO}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "ffprobe failed (${rc}) on ${FBSIM_VIDEO}: ${err}")
endif()
foreach(expected "width=${FBSIM_WIDTH}" "height=${FBSIM_HEIGHT}" "pix_fmt=yuv420p" "nb_read_frames=${n_frames}")
  if(NOT out MATCHES "(^|\n)${expected}(\n|$)")
    message(FATAL_ERROR "${FBSIM_VIDEO}: expected ${expected} (${n_frames} PNG frames in ${FBSIM_FRAMES}); ffprobe says:\n${out}")
  endif()
endforeach()
message(STATUS "${FBSIM_VIDEO}: ${n_frames} frames of ${FBSIM_WIDTH}x${FBSIM_HEIGHT} decoded")
