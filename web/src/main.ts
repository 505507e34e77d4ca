// Boots the page: the views, the handlers that call the app (app/), and the start on the
// bundled drawing. app/ holds the logic, ui/ the DOM; app/ reaches the page only through
// the View it is given here.
import { loadDefaults } from "./app/demo";
import { describe } from "./app/errors";
import { pickJoint } from "./app/selection";
import { attachView } from "./app/view";
import "./style.css";
import { listenControls } from "./ui/controls";
import { $ } from "./ui/dom";
import { listenKeyboard } from "./ui/keyboard";
import { Overlay } from "./ui/overlay";
import { Page } from "./ui/page";
import { listenPointer } from "./ui/pointer";
import { exposeForTests } from "./ui/probe";
import { View3D } from "./ui/view3d";

function openView3D(): View3D | null {
  try {
    return new View3D($("view3d"), pickJoint);
  } catch (e) {
    $("view3d").textContent = `The 3D view needs WebGL: ${describe(e)}`;
    return null;
  }
}

const page = new Page(new Overlay($<HTMLCanvasElement>("overlay")), openView3D());
attachView(page);
listenPointer(page);
listenControls();
listenKeyboard();
new ResizeObserver(() => page.render()).observe($("picture"));
exposeForTests(page);
void loadDefaults().then(() => page.render());
