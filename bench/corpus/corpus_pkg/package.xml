<?xml version="1.0"?>
<package format="2">
  <name>corpus_pkg</name>
  <version>0.0.1</version>
  <description>Meshes of robosim's import corpus (bench/bench_corpus.py)</description>
  <maintainer email="robosim@example.org">robosim</maintainer>
  <license>BSD</license>
</package>
