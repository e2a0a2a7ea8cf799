# -DCONFGATE_SANITIZE=address,undefined instruments every target.
if(CONFGATE_SANITIZE)
  add_compile_options(-fsanitize=${CONFGATE_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${CONFGATE_SANITIZE})
endif()
