/* What the site adds to its pages for readers of every kind (book/_config.yml loads it on each
   page; the browser tests check each promise):

   - A slider handle is named by its slider's label and speaks its value as the readout shows it
     ("gamma = 0.9"), not the widget manager's index ("3"): aria-label and aria-valuetext, kept in
     step with the readout as the slider moves.
   - A table that scrolls sideways inside a widget can be reached and scrolled by keyboard.
   - A progress bar's label and figures wrap at their spaces in a narrow column: tqdm writes
     them with figure spaces (U+2007), which never break, so a phone cut "100%" in two.
   - An animated GIF plays a bounded number of times (sbrlib.show_gif writes it so), and gets a
     Pause button, which holds the frame shown, and a Replay button, which plays it from the
     start.
   - Closing a sidebar opened as a dialog (a phone's) with Escape gives focus back to its toggle.
   - Buttons are named by what they show: the search button's name includes its shortcut, the
     mode button's says which mode it is in, and a hidden cell's toggle ("Show solution") is
     named by its text, not myst-nb's "Toggle hidden content".

   Widgets render after the page has loaded, so everything is (re)applied whenever the article
   changes. */
(() => {
  "use strict";

  const text = (element) => (element ? element.textContent.trim() : "");

  function labelSlider(slider) {
    const handle = slider.querySelector(".noUi-handle[role=slider]");
    const readout = slider.querySelector(".widget-readout");
    if (!handle || !readout) return;
    const name = text(slider.querySelector(".widget-label")) || "slider";
    const update = () => {
      const spoken = `${name} = ${text(readout)}`;
      if (handle.getAttribute("aria-label") !== name) handle.setAttribute("aria-label", name);
      if (handle.getAttribute("aria-valuetext") !== spoken) {
        handle.setAttribute("aria-valuetext", spoken);
      }
    };
    update();
    if (handle.dataset.sbrNamed) return;
    handle.dataset.sbrNamed = "yes";
    // the widget manager rewrites aria-valuetext, then the readout, at every move
    const watch = new MutationObserver(update);
    watch.observe(handle, {attributes: true, attributeFilter: ["aria-valuenow", "aria-valuetext"]});
    watch.observe(readout, {childList: true, characterData: true, subtree: true});
  }

  function reachTable(box) {
    if (box.hasAttribute("tabindex")) return;
    box.setAttribute("tabindex", "0");
    box.setAttribute("role", "region");
    box.setAttribute("aria-label", "table (scrolls sideways)");
  }

  function button(label, onClick) {
    const element = document.createElement("button");
    element.type = "button";
    element.textContent = label;
    element.addEventListener("click", onClick);
    return element;
  }

  function controlAnimation(image) {
    if (image.dataset.sbrControls) return;
    image.dataset.sbrControls = "yes";
    const source = image.currentSrc || image.src;
    let replays = 0;
    const still = document.createElement("canvas");
    still.setAttribute("role", "img");
    still.hidden = true;
    const pause = button("Pause", () => {
      // the frame on screen, drawn once: the GIF itself cannot be stopped
      still.width = image.naturalWidth;
      still.height = image.naturalHeight;
      still.style.width = `${image.getBoundingClientRect().width}px`;
      still.getContext("2d").drawImage(image, 0, 0);
      still.setAttribute("aria-label", `${image.alt} (paused)`);
      still.hidden = false;
      image.hidden = true;
      pause.disabled = true;
      replay.focus();
    });
    const replay = button("Replay", () => {
      replays += 1;
      const url = new URL(source, document.baseURI);
      url.searchParams.set("replay", replays); // a new image: the GIF starts again
      image.src = url.href;
      image.hidden = false;
      still.hidden = true;
      pause.disabled = false;
    });
    pause.setAttribute("aria-label", `Pause the animation: ${image.alt}`);
    replay.setAttribute("aria-label", `Replay the animation: ${image.alt}`);
    const controls = document.createElement("div");
    controls.className = "sbr-animation-controls";
    controls.append(pause, replay);
    image.after(still, controls);
  }

  function apply() {
    document.querySelectorAll("article .widget-slider").forEach(labelSlider);
    document.querySelectorAll("article .widget-html-content")
      .forEach((box) => box.querySelector("table") && reachTable(box));
    document.querySelectorAll("article .widget-hbox:has(> .widget-hprogress) .widget-html-content")
      .forEach((box) => {
        if (box.textContent.includes("\u2007")) {
          box.textContent = box.textContent.replace(/\u2007/g, " ");
        }
      });
    document.querySelectorAll('article img[src$=".gif"], article img[src*=".gif?"]')
      .forEach(controlAnimation);
  }

  function nameButtons() {
    document.querySelectorAll('summary[aria-label="Toggle hidden content"]')
      .forEach((toggle) => text(toggle) && toggle.removeAttribute("aria-label"));
    const search = document.querySelector(".search-button-field");
    if (search) search.setAttribute("aria-label", text(search).replace(/\s+/g, " "));
    document.querySelectorAll(".theme-switch-button").forEach((mode) => {
      const say = () => mode.setAttribute(
        "aria-label", `Color mode: ${document.documentElement.dataset.mode || "auto"}`);
      say();
      new MutationObserver(say).observe(
        document.documentElement, {attributes: true, attributeFilter: ["data-mode"]});
    });
  }

  function focusToggleOnClose() {
    for (const side of ["primary", "secondary"]) {
      const dialog = document.getElementById(`pst-${side}-sidebar-modal`);
      if (!dialog) continue;
      dialog.addEventListener("close", () => {
        const toggle = [...document.querySelectorAll(`.${side}-toggle`)]
          .find((element) => element.offsetParent !== null);
        if (toggle) toggle.focus();
      });
    }
  }

  document.addEventListener("DOMContentLoaded", () => {
    nameButtons();
    focusToggleOnClose();
    apply();
    let queued = false;
    new MutationObserver(() => {
      if (queued) return;
      queued = true;
      requestAnimationFrame(() => { queued = false; apply(); });
    }).observe(document.querySelector("article") || document.body,
               {childList: true, subtree: true});
  });
})();
