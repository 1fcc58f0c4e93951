<?xml version="1.0" encoding="UTF-8"?>
<!-- File types of DEMEA Studio, installed to share/mime/packages (shared-mime-info). -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <!-- A bundle is a safetensors file: 8 bytes of header length, then the JSON header, which the
       engine (tensor_file.cpp) always starts with its metadata entry. -->
  <mime-type type="application/x-demea-bundle">
    <comment>DEMEA model bundle</comment>
    <generic-icon name="application-x-generic"/>
    <glob pattern="*.demea"/>
    <magic priority="60">
      <match type="string" offset="8" value="{&quot;__metadata__&quot;:{&quot;demea&quot;:"/>
    </magic>
  </mime-type>
  <!-- An editing session is JSON whose "format" is "demea-studio-session" (session_file.hpp). -->
  <mime-type type="application/x-demea-session">
    <comment>DEMEA Studio editing session</comment>
    <sub-class-of type="application/json"/>
    <generic-icon name="application-x-generic"/>
    <glob pattern="*.demea-session"/>
    <magic priority="60">
      <match type="string" offset="0:4096" value="&quot;demea-studio-session&quot;"/>
    </magic>
  </mime-type>
</mime-info>
