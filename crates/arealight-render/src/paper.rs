//! The paper's figures (Tanaka & Takahashi 1991, §4) as built-in scenes.
