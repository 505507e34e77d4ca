// Boots the page: the views, the handlers that call the app (app/), and the start on the
// bundled drawing. app/ holds the logic, ui/ the DOM; app/ reaches the page only through
// the View it is given here.
import { loadDefaults } from "./app/demo";
import { describe } from "./app/errors";
import { pickJoint } from "./app/selection";
import { attachView } from "./app/view";
import "./style.css";
import { listenControls } from "./ui/controls";
import { listenDetect } from "./ui/detect";
import { $ } from "./ui/dom";
import { listenKeyboard } from "./ui/keyboard";
import { listenMapping } from "./ui/mapping";
import { Overlay } from "./ui/overlay";
import { Page } from "./ui/page";
import { listenPointer } from "./ui/pointer";
import { exposeForTests } from "./ui/probe";
import { View3D } from "./ui/view3d";
import { BodyOnPicture } from "./ui/body/onpicture";

function openView3D(): View3D | null {
  try {
    return new View3D($("view3d"), pickJoint, () => page.render());
  } catch (e) {
    $("view3d").textContent = `The 3D view needs WebGL: ${describe(e)}`;
    return null;
  }
}

const view3d = openView3D();
const page: Page = new Page(
  new Overlay($<HTMLCanvasElement>("overlay")),
  view3d,
  view3d && new BodyOnPicture($<HTMLCanvasElement>("body-overlay")),
);
attachView(page);
listenPointer(page);
listenControls();
listenDetect(page.overlay);
listenMapping();
listenKeyboard();
new ResizeObserver(() => page.render()).observe($("picture"));
exposeForTests(page);
void loadDefaults().then(() => page.render());
