// Search results read as text: Sphinx builds each result's snippet from the page's text, where
// math is still TeX ("\(\gamma\)"). This turns the math of a snippet into readable text (Greek
// letters and common symbols as characters, TeX's braces and spacing dropped) before Sphinx cuts
// the snippet out of it.
(() => {
  const SYMBOLS = {
    alpha: "α", beta: "β", gamma: "γ", delta: "δ", epsilon: "ε", varepsilon: "ε", eta: "η",
    theta: "θ", lambda: "λ", mu: "μ", pi: "π", rho: "ρ", sigma: "σ", tau: "τ", phi: "φ",
    omega: "ω", Delta: "Δ", Gamma: "Γ", Sigma: "Σ", nabla: "∇", sum: "Σ", infty: "∞",
    cdot: "·", times: "×", leq: "≤", le: "≤", geq: "≥", ge: "≥", approx: "≈", neq: "≠",
    to: "→", rightarrow: "→", leftarrow: "←", gets: "←", in: "∈", pm: "±", log: "log",
    exp: "exp", max: "max", min: "min", arg: "arg", mathbb: "", mathrm: "", text: "",
    operatorname: "", left: "", right: "", frac: "", quad: " ", qquad: " ",
  };
  const readable = (tex) => tex
    .replace(/\\([A-Za-z]+)/g, (whole, name) => (name in SYMBOLS ? SYMBOLS[name] : name))
    .replace(/\\[,;:! ]/g, " ")
    .replace(/[{}]/g, "")
    .replace(/\s+/g, " ")
    .trim();
  const MATH = /\\\(([\s\S]*?)\\\)|\\\[([\s\S]*?)\\\]|\$\$([\s\S]*?)\$\$/g;
  const install = () => {
    if (typeof Search === "undefined" || typeof Search.htmlToText !== "function") return;
    const htmlToText = Search.htmlToText;
    Search.htmlToText = (htmlString, anchor) => htmlToText(htmlString, anchor)
      .replace(MATH, (whole, inline, display, dollars) => readable(inline ?? display ?? dollars));
  };
  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", install);
  } else {
    install();
  }
})();
